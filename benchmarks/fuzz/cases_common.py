"""What the case generators share: :class:`_Suite`, which collects the cases over the
templates and kinds, the slot helpers, and builders of changed ``.npz`` and JSON files."""

from __future__ import annotations

import io
import json
from collections.abc import Iterable, Sequence

import numpy as np

from benchmarks.fuzz.fixtures import Fixtures
from benchmarks.fuzz.rules import REFUSE, Case, Step
from benchmarks.fuzz.templates import kinds, templates


class _Suite:
    """Collects cases; every name is unique within its verb."""

    def __init__(self, fx: Fixtures) -> None:
        self.fx = fx
        self.t = templates(fx)
        self.k = kinds(fx)
        self.cases: list[Case] = []

    def add(self, verb: str, name: str, argv: Sequence[str], expect: str = REFUSE, *,
            files: Iterable[tuple[str, bytes]] = (), dirs: Iterable[str] = (),
            outputs: Sequence[str] | None = None, quick: bool = False,
            timeout_s: float | None = None, fresh: bool = False) -> None:  # fmt: skip
        """One single-step case; ``outputs`` default to the verb's template's."""
        outs = self.t[verb].outputs if outputs is None and verb in self.t else (outputs or ())
        timeout = timeout_s or (30.0 if expect == REFUSE else 90.0)
        self.cases.append(Case(verb, name, (Step(tuple(argv), expect, tuple(outs)),),
                               tuple(files), tuple(dirs), quick=quick, timeout_s=timeout,
                               display=verb == "view", fresh=fresh))  # fmt: skip

    def argv(self, verb: str, extra: Sequence[str] = (), **slots: str | None) -> tuple[str, ...]:
        """``verb``'s template with ``slots`` and ``extra`` (a render through a camera file
        leaves the image size to it)."""
        if verb == "render" and slots.get("camera"):
            slots = {"width": None, "height": None, **slots}
        return self.t[verb].argv(extra, **slots)


def _slot_context(fx: Fixtures, verb: str, slot: str, kind: str) -> dict[str, str]:
    """Other slots a damaged slot needs set (an AMC's skeleton, an overlay's camera)."""
    if verb == "import" and slot == "asf":
        return {"input": str(fx.amc)}
    if verb == "import" and kind == "amc":
        return {"asf": str(fx.asf)}
    if verb == "render" and slot == "overlay":
        return {"camera": str(fx.syn_camera)}
    return {}


def _slot_value(slot: str, path: str) -> str:
    return f"1={path}" if slot == "replace" else path


def _npz_arrays(data: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(data)) as z:
        return {k: z[k] for k in z.files}


def _npz_with(data: bytes, **changes: object) -> bytes:
    """The ``.npz`` ``data`` with arrays replaced (a value of None drops the key)."""
    arrays = _npz_arrays(data)
    for key, value in changes.items():
        if value is None:
            arrays.pop(key, None)
        else:
            arrays[key] = value  # type: ignore[assignment]
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # object arrays are pickled: a file the reader must refuse
    return buf.getvalue()


def _json_bytes(doc: object) -> bytes:
    return json.dumps(doc).encode()


def _with(doc: dict, path: Sequence[object], value: object) -> dict:
    """A deep copy of ``doc`` with the value at ``path`` set (``_DROP`` removes it)."""
    out = json.loads(json.dumps(doc))
    parent = out
    for key in path[:-1]:
        parent = parent[key]
    if value is _DROP:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return out


_DROP = object()
DEEP_JSON = b"[" * 100_000 + b"]" * 100_000


def _with_out(argv: tuple[str, ...], out: str) -> tuple[str, ...]:
    i = argv.index("--out")
    return (*argv[: i + 1], out, *argv[i + 2 :])
