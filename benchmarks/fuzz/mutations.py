"""Seeded random mutations of input files, by style: bytes (flips, cuts, spans), text
(odd numbers, lines, words), JSON (odd values, keys and elements) and ``.npz`` (odd
arrays, keys dropped or added). :func:`mutations` gives the same files every run."""

from __future__ import annotations

import io
import json
import random
import re
from collections.abc import Iterator

import numpy as np

WEIRD_TEXT_NUMBERS = ("nan", "NaN", "inf", "-inf", "1e300", "-1e300", "1e-300", "0", "-0",
                      "-1", "1e309", "9" * 40, "0.0.0", "1e", "x", "", "1,5", "0x1F")  # fmt: skip
WEIRD_JSON_VALUES: tuple[object, ...] = (
    float("nan"), float("inf"), float("-inf"), 1e300, -1e300, 1e-300, 0, -1, 0.5, 10**30,
    -(10**30), "x", "", "NaN", None, True, [], {}, [1, 2], {"a": 1}, [[[[[[[[]]]]]]]],
)  # fmt: skip
NUMBER = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def mutate_bytes(data: bytes, rng: random.Random) -> bytes:
    """One random byte-level damage: flipped bits, a span deleted, duplicated, zeroed or
    replaced by random bytes, or a truncation."""
    b = bytearray(data)
    n = max(len(b), 1)
    op = rng.choice(("flip", "delete", "duplicate", "insert", "zero", "truncate"))
    i = rng.randrange(n)
    span = rng.randint(1, max(1, min(64, n // 4)))
    if op == "flip":
        for _ in range(rng.randint(1, 8)):
            k = rng.randrange(n)
            if k < len(b):
                b[k] ^= 1 << rng.randrange(8)
    elif op == "delete":
        del b[i : i + span]
    elif op == "duplicate":
        b[i:i] = b[i : i + span]
    elif op == "insert":
        b[i:i] = bytes(rng.randrange(256) for _ in range(span))
    elif op == "zero":
        b[i : i + span] = bytes(len(b[i : i + span]))
    else:
        del b[rng.randrange(n) :]
    return bytes(b)


def mutate_text(data: bytes, rng: random.Random) -> bytes:
    """One random damage to a text format: numbers replaced by odd ones (NaN, 1e300,
    "", ...), a line deleted, duplicated or moved, a word dropped, or byte damage."""
    op = rng.choice(("numbers", "numbers", "numbers", "line", "word", "bytes"))
    if op == "numbers":
        matches = list(NUMBER.finditer(data))
        if matches:
            out = bytearray(data)
            for m in sorted(rng.sample(matches, min(len(matches), rng.randint(1, 3))),
                            key=lambda m: -m.start()):  # fmt: skip
                out[m.start() : m.end()] = rng.choice(WEIRD_TEXT_NUMBERS).encode()
            return bytes(out)
    if op == "line":
        lines = data.split(b"\n")
        i = rng.randrange(len(lines))
        how = rng.choice(("delete", "duplicate", "move"))
        if how == "delete":
            del lines[i]
        elif how == "duplicate":
            lines.insert(i, lines[i])
        else:
            lines.insert(rng.randrange(len(lines)), lines.pop(i))
        return b"\n".join(lines)
    if op == "word":
        words = list(re.finditer(rb"[A-Za-z_]+", data))
        if words:
            m = rng.choice(words)
            return data[: m.start()] + data[m.end() :]
    return mutate_bytes(data, rng)


def _json_paths(doc: object, prefix: tuple = ()) -> list[tuple]:
    paths = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            paths += _json_paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            paths += _json_paths(v, (*prefix, i))
    return paths


def _parent(doc: object, path: tuple) -> object:
    for key in path[:-1]:
        doc = doc[key]  # type: ignore[index]
    return doc


def mutate_json(data: bytes, rng: random.Random) -> bytes:
    """One random damage to a JSON document: a value replaced by an odd one (NaN, 1e300,
    10**30, a string, null, a container), a key or element removed or added, two list
    elements swapped; a quarter of them byte-level instead."""
    if rng.random() < 0.25:
        return mutate_text(data, rng)
    doc = json.loads(data)
    paths = [p for p in _json_paths(doc) if p]
    if not paths:
        return mutate_text(data, rng)
    path = rng.choice(paths)
    parent = _parent(doc, path)
    op = rng.choice(("replace", "replace", "replace", "remove", "add", "swap"))
    if op == "replace":
        parent[path[-1]] = rng.choice(WEIRD_JSON_VALUES)  # type: ignore[index]
    elif op == "remove":
        del parent[path[-1]]  # type: ignore[attr-defined]
    elif op == "add" and isinstance(parent, dict):
        parent[rng.choice(("extra", "frame", "fps", "height_m", "weight"))] = rng.choice(WEIRD_JSON_VALUES)
    elif op == "swap" and isinstance(parent, list) and len(parent) > 1:
        i, j = rng.sample(range(len(parent)), 2)
        parent[i], parent[j] = parent[j], parent[i]
    else:
        parent[path[-1]] = rng.choice(WEIRD_JSON_VALUES)  # type: ignore[index]
    return json.dumps(doc).encode()


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


def _odd_array(a: np.ndarray, rng: random.Random) -> np.ndarray:
    """``a`` with one odd change: a non-finite or huge element, strings, another shape,
    no rows, or another dtype."""
    op = rng.choice(("value", "value", "value", "strings", "shape", "empty", "dtype"))
    if op == "value" and a.dtype.kind in "biuf" and a.size:
        out = a.astype(np.float64).copy()
        out.flat[rng.randrange(out.size)] = rng.choice((np.nan, np.inf, -np.inf, 1e300, -1e300, 0.0, -1.0))
        return out
    if op == "strings" or a.dtype.kind not in "biufb":
        return np.full(max(a.size, 1), rng.choice(("x", "nan", "", "hitogata-ica")))
    if op == "shape":
        return a.reshape(-1)[: max(a.size - 1, 0)] if a.ndim <= 1 else np.swapaxes(a, 0, -1)
    if op == "empty":
        return a[:0] if a.ndim else np.array([], dtype=a.dtype)
    return a.astype(rng.choice((np.int8, np.complex128, np.bool_, np.float16)))


def mutate_npz(data: bytes, rng: random.Random) -> bytes:
    """One random damage to an ``.npz``: an array changed (:func:`_odd_array`), dropped,
    a scalar made an array, an unknown key added; a third of them byte-level instead."""
    if rng.random() < 1 / 3:
        return mutate_bytes(data, rng)
    with np.load(io.BytesIO(data)) as z:
        arrays = {k: z[k] for k in z.files}
    key = rng.choice(sorted(arrays))
    op = rng.choice(("array", "array", "array", "drop", "scalar", "extra"))
    if op == "array":
        arrays[key] = _odd_array(arrays[key], rng)
    elif op == "drop":
        del arrays[key]
    elif op == "scalar":
        arrays[key] = np.atleast_1d(arrays[key]).repeat(2)
    else:
        arrays["extra"] = np.array([np.nan])
    return _npz_bytes(arrays)


MUTATORS = {"text": mutate_text, "json": mutate_json, "npz": mutate_npz, "bytes": mutate_bytes}


def mutations(kind: str, data: bytes, style: str, n: int) -> Iterator[tuple[int, bytes]]:
    """``n`` seeded mutations of ``data`` (seed ``kind:i``), each different from ``data``."""
    mutate = MUTATORS[style]
    for i in range(n):
        rng = random.Random(f"{kind}:{i}")
        out = data
        for _ in range(8):
            out = mutate(data, rng)
            if out != data:
                break
        yield i, out
