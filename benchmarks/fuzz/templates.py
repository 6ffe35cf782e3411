"""Command templates and input kinds.

:func:`templates`: every verb's valid, cheap command line with named input slots
(:class:`Template`); :func:`kinds`: every input kind with a valid example, another
kind's file and its mutation style (:class:`Kind`); :func:`damaged_files`: the generic
damage every slot gets; :data:`SLOTS`: which slot of which verb takes which kind.
"""

from __future__ import annotations

import random
import re
from collections.abc import Sequence
from dataclasses import dataclass

from benchmarks.fuzz.fixtures import Fixtures
from benchmarks.fuzz.paths import CAM01_VIDEO, MOTIONS, POSE2SIM_TOML
from benchmarks.fuzz.rules import ANY, REFUSE, d

MARKER = re.compile(r"<(\w+)>")


@dataclass(frozen=True)
class Template:
    """A verb's valid command line with named input slots (``<motion>``).

    A slot whose value is None is left out, with the option before it.
    """

    verb: str
    tokens: tuple[str, ...]
    slots: dict[str, str | None]
    outputs: tuple[str, ...] = ()

    def argv(self, extra: Sequence[str] = (), **slots: str | None) -> tuple[str, ...]:
        """The command line with ``slots`` replacing the defaults, then ``extra``."""
        values = {**self.slots, **slots}
        out: list[str] = []
        for tok in self.tokens:
            m = MARKER.search(tok)
            if m:
                value = values[m.group(1)]
                if value is None:
                    if out and out[-1].startswith("--"):
                        out.pop()
                    continue
                tok = tok.replace(m.group(0), value)
            out.append(tok)
        return (*out, *extra)


SYNTH_OUTPUTS = ("s/", "s/video.mp4", "s/camera.json", "s/keyframes.json", "s/truth.npz")


def templates(fx: Fixtures) -> dict[str, Template]:
    """Every verb's valid, cheap command line (tiny images, few frames, spline estimates)."""
    t = [
        Template("body", ("body", "--out", d("body.xml")), {}, ("body.xml",)),
        Template("camera", ("camera", "--from", "<calib>", "--name", "<name>", "--video",
                            "<video>", "--out", d("cam.json")),
                 {"calib": str(POSE2SIM_TOML), "name": "cam01", "video": None}, ("cam.json",)),
        Template("demo", ("demo", "--out", d("demo")), {}, ("demo/", "demo/*")),
        Template("estimate", ("estimate", "<video>", "--keyframes", "<keyframes>", "--camera",
                              "<camera>", "--landmarks", "<landmarks>", "--out", d("est.npz"),
                              "--report", "<report>", "--method", "spline", "--quiet"),
                 {"video": str(fx.syn_video), "keyframes": str(fx.keys),
                  "camera": str(fx.syn_camera), "landmarks": None, "report": None}, ("est.npz",)),
        Template("evaluate", ("evaluate", "<estimate>", "<truth>", "--json"),
                 {"estimate": str(fx.est), "truth": str(fx.truth)}),
        Template("export", ("export", "<motion>", "--out", d("out.csv")),
                 {"motion": str(fx.walk)}, ("out.csv",)),
        Template("ica fit", ("ica", "fit", "<motion>", "--out", d("ica.npz")),
                 {"motion": str(fx.walk)}, ("ica.npz",)),
        Template("ica plot", ("ica", "plot", "<ica>", "<motion>", "--out", d("fig.png")),
                 {"ica": str(fx.ica), "motion": str(fx.walk)}, ("fig.png",)),
        Template("ica edit", ("ica", "edit", "<motion>", "--ica", "<ica>", "--gain", "1=1.5",
                              "--replace", "<replace>", "--out", d("edit.npz")),
                 {"motion": str(fx.walk), "ica": str(fx.ica), "replace": None}, ("edit.npz",)),
        Template("ica isolate", ("ica", "isolate", "<motion>", "--ica", "<ica>", "--component",
                                 "1", "--out", d("c1.npz")),
                 {"motion": str(fx.walk), "ica": str(fx.ica)}, ("c1.npz",)),
        Template("import", ("import", "<input>", "--asf", "<asf>", "--map", "<map>", "--out",
                            d("m.npz")),
                 {"input": str(MOTIONS / "deepmimic_walk.bvh"), "asf": None, "map": None},
                 ("m.npz",)),
        Template("info", ("info", "<motion>"), {"motion": str(fx.walk)}),
        Template("interpolate", ("interpolate", "<story>", "--ica", "<ica>", "--mode", "<mode>",
                                 "--out", d("interp.npz")),
                 {"story": str(fx.story), "ica": None, "mode": "joint"}, ("interp.npz",)),
        Template("keyframes", ("keyframes", "<video>", "--landmarks", "<landmarks>", "--camera",
                               "<camera>", "--frames", "0,29", "--out", d("keys.json")),
                 {"video": str(CAM01_VIDEO), "landmarks": str(fx.landmarks), "camera": str(fx.cam)},
                 ("keys.json",)),
        Template("landmarks", ("landmarks", "<video>", "--out", d("lm.npz")),
                 {"video": str(fx.clip)}, ("lm.npz",)),
        Template("plot", ("plot", "<motion>", "--out", d("plot.png")),
                 {"motion": str(fx.short)}, ("plot.png",)),
        Template("render", ("render", "<motion>", "--camera", "<camera>", "--overlay", "<overlay>",
                            "--out", d("r.mp4"), "--width", "<width>", "--height", "<height>",
                            "--fast"),
                 {"motion": str(fx.short), "camera": None, "overlay": None, "width": "64",
                  "height": "48"}, ("r.mp4",)),
        Template("synth", ("synth", "<motion>", "--camera", "<camera>", "--out", d("s"),
                           "--width", "64", "--height", "48", "--every", "4"),
                 {"motion": str(fx.short), "camera": None}, SYNTH_OUTPUTS),
        Template("torques", ("torques", "<motion>", "--out", d("tau.csv")),
                 {"motion": str(fx.short)}, ("tau.csv",)),
        Template("view", ("view", "<motion>", "--camera", "<camera>", "--exit-after", "0.5"),
                 {"motion": str(fx.short), "camera": None}),
    ]  # fmt: skip
    return {tpl.verb: tpl for tpl in t}


@dataclass(frozen=True)
class Kind:
    """An input file kind: extension, a valid example, another kind's file of the same
    extension (or text of another format), and its mutation style."""

    ext: str
    valid: bytes
    other: bytes
    style: str


def kinds(fx: Fixtures) -> dict[str, Kind]:
    """Every input kind the verbs read."""
    bvh = (MOTIONS / "deepmimic_walk.bvh").read_bytes()
    return {
        "motion": Kind(".npz", fx.read("walk"), fx.read("ica"), "npz"),
        "motion_csv": Kind(".csv", fx.read("walk_csv"), fx.read("curve"), "text"),
        "motion_json": Kind(".json", fx.read("walk_json"), fx.read("story"), "json"),
        "bvh": Kind(".bvh", bvh, fx.read("walk_json"), "text"),
        "amc": Kind(".amc", fx.read("amc"), bvh, "text"),
        "asf": Kind(".asf", fx.read("asf"), fx.read("amc"), "text"),
        "poses": Kind(".json", fx.read("keys"), fx.read("syn_camera"), "json"),
        "story": Kind(".json", fx.read("story"), fx.read("syn_camera"), "json"),
        "camera": Kind(".json", fx.read("syn_camera"), fx.read("story"), "json"),
        "toml": Kind(".toml", POSE2SIM_TOML.read_bytes(), fx.read("yaml"), "text"),
        "yaml": Kind(".yml", fx.read("yaml"), POSE2SIM_TOML.read_bytes(), "text"),
        "ica": Kind(".npz", fx.read("ica"), fx.read("walk"), "npz"),
        "landmarks": Kind(".npz", fx.read("landmarks"), fx.read("walk"), "npz"),
        "video": Kind(".mp4", fx.read("clip"), fx.read("walk"), "bytes"),
        "map": Kind(".json", fx.read("name_map"), fx.read("story"), "json"),
        "curve": Kind(".txt", fx.read("curve"), bvh, "text"),
    }


def _truncated(data: bytes) -> bytes:
    """The first half of ``data``, cut inside a line."""
    cut = len(data) // 2
    while cut > 1 and data[cut - 1 : cut] in (b"\n", b"\r", b" "):
        cut -= 1
    return data[:cut]


TRUNCATED_MAY_BE_VALID = {"video", "toml"}
"""Kinds whose first half can itself be a valid file (a shorter video, whole cameras)."""


def damaged_files(kind: str, k: Kind, png: bytes) -> list[tuple[str, str, tuple, tuple, str]]:
    """The generic damage to an input of kind ``kind``: (name, path argument, files,
    folders, expectation) for a missing file, an empty one, a truncated one, a PNG or
    another kind's file under the extension, random bytes, a folder, and a missing file
    whose name holds a newline."""
    ext = k.ext
    garbage = random.Random(f"garbage:{kind}").randbytes(2048)
    trunc = ANY if kind in TRUNCATED_MAY_BE_VALID else REFUSE
    return [
        ("missing", d(f"missing{ext}"), (), (), REFUSE),
        ("empty", d(f"empty{ext}"), ((f"empty{ext}", b""),), (), REFUSE),
        ("truncated", d(f"trunc{ext}"), ((f"trunc{ext}", _truncated(k.valid)),), (), trunc),
        ("png", d(f"image{ext}"), ((f"image{ext}", png),), (), REFUSE),
        ("other-kind", d(f"other{ext}"), ((f"other{ext}", k.other),), (), REFUSE),
        ("garbage", d(f"garbage{ext}"), ((f"garbage{ext}", garbage),), (), REFUSE),
        ("folder", d(f"folder{ext}"), (), (f"folder{ext}",), REFUSE),
        ("newline-name", d(f"no\nsuch{ext}"), (), (), REFUSE),
    ]


SLOTS: tuple[tuple[str, str, str], ...] = (
    ("camera", "calib", "toml"), ("camera", "video", "video"),
    ("estimate", "video", "video"), ("estimate", "keyframes", "poses"),
    ("estimate", "camera", "camera"), ("estimate", "landmarks", "landmarks"),
    ("evaluate", "estimate", "motion"), ("evaluate", "truth", "motion"),
    ("export", "motion", "motion"), ("export", "motion", "motion_csv"),
    ("export", "motion", "motion_json"), ("export", "motion", "bvh"),
    ("ica fit", "motion", "motion"), ("ica plot", "ica", "ica"), ("ica plot", "motion", "motion"),
    ("ica edit", "motion", "motion"), ("ica edit", "ica", "ica"), ("ica edit", "replace", "curve"),
    ("ica isolate", "motion", "motion"), ("ica isolate", "ica", "ica"),
    ("import", "input", "bvh"), ("import", "input", "amc"), ("import", "asf", "asf"),
    ("import", "map", "map"),
    ("info", "motion", "motion"), ("info", "motion", "motion_csv"),
    ("info", "motion", "motion_json"), ("info", "motion", "bvh"), ("info", "motion", "amc"),
    ("interpolate", "story", "story"), ("interpolate", "ica", "ica"),
    ("keyframes", "video", "video"), ("keyframes", "landmarks", "landmarks"),
    ("keyframes", "camera", "camera"),
    ("landmarks", "video", "video"),
    ("plot", "motion", "motion"),
    ("render", "motion", "motion"), ("render", "motion", "bvh"), ("render", "camera", "camera"),
    ("render", "overlay", "video"),
    ("synth", "motion", "motion"), ("synth", "camera", "camera"),
    ("torques", "motion", "motion"),
    ("view", "motion", "motion"), ("view", "camera", "camera"),
)  # fmt: skip
"""(verb, slot, kind): which input of which verb gets the damage of each kind."""
