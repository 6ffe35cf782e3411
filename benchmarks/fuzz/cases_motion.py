"""Cases of crafted motions: motion ``.npz`` files, BVH files and ASF/AMC pairs with one
thing wrong (and unusual but valid variants)."""

from __future__ import annotations

import re

import numpy as np

from benchmarks.fuzz.cases_common import _npz_arrays, _npz_with, _Suite
from benchmarks.fuzz.paths import MOTIONS
from benchmarks.fuzz.rules import ANY, OK, REFUSE, d


def _qpos_with(qpos: np.ndarray, rows: slice | int, cols: slice | int, value: float) -> np.ndarray:
    q = qpos.copy()
    q[rows, cols] = value
    return q


def crafted_motions(walk: bytes) -> list[tuple[str, bytes, str]]:
    """Motion ``.npz`` files with one thing wrong (or, for the controls, unusual but valid)."""
    q = _npz_arrays(walk)["qpos"]
    return [
        ("qpos of strings", _npz_with(walk, qpos=q.astype(str)), REFUSE),
        ("qpos of objects (pickled)", _npz_with(walk, qpos=q.astype(object)), REFUSE),
        ("qpos complex", _npz_with(walk, qpos=q.astype(complex)), REFUSE),
        ("a hinge at 1e300 rad", _npz_with(walk, qpos=_qpos_with(q, 5, 10, 1e300)), REFUSE),
        ("a hinge NaN", _npz_with(walk, qpos=_qpos_with(q, 3, 12, np.nan)), REFUSE),
        ("a hinge inf", _npz_with(walk, qpos=_qpos_with(q, 3, 12, np.inf)), REFUSE),
        ("root at 1e300 m", _npz_with(walk, qpos=_qpos_with(q, slice(None), 0, 1e300)), REFUSE),
        ("zero quaternion", _npz_with(walk, qpos=_qpos_with(q, 2, slice(3, 7), 0.0)), REFUSE),
        ("quaternion NaN", _npz_with(walk, qpos=_qpos_with(q, 2, 3, np.nan)), REFUSE),
        ("fps 1e300", _npz_with(walk, fps=np.float64(1e300)), REFUSE),
        ("fps 0", _npz_with(walk, fps=np.float64(0)), REFUSE),
        ("fps NaN", _npz_with(walk, fps=np.float64(np.nan)), REFUSE),
        ("fps -30", _npz_with(walk, fps=np.float64(-30)), REFUSE),
        ("fps a string", _npz_with(walk, fps=np.str_("30")), REFUSE),
        ("fps two numbers", _npz_with(walk, fps=np.array([30.0, 30.0])), REFUSE),
        ("no fps", _npz_with(walk, fps=None), REFUSE),
        ("no qpos", _npz_with(walk, qpos=None), REFUSE),
        ("qpos no frames", _npz_with(walk, qpos=q[:0]), REFUSE),
        ("qpos 36 columns", _npz_with(walk, qpos=q[:, :36]), REFUSE),
        ("qpos one-dimensional", _npz_with(walk, qpos=q[0]), REFUSE),
        ("qpos three-dimensional", _npz_with(walk, qpos=q[None]), REFUSE),
        ("joint names of another body", _npz_with(walk, joint_names=np.array([f"j{i}" for i in range(30)])), REFUSE),
        ("a foreign format field", _npz_with(walk, format=np.str_("hitogata-ica")), REFUSE),
        ("height NaN", _npz_with(walk, height_m=np.float64(np.nan)), REFUSE),
        ("height -1.7", _npz_with(walk, height_m=np.float64(-1.7)), REFUSE),
        ("height 1e300", _npz_with(walk, height_m=np.float64(1e300)), REFUSE),
        ("mass 0", _npz_with(walk, mass_kg=np.float64(0)), REFUSE),
        ("sex robot", _npz_with(walk, sex=np.str_("robot")), REFUSE),
        ("an extra key (valid)", _npz_with(walk, notes=np.str_("mine")), OK),
        ("no format or names (valid)", _npz_with(walk, format=None, version=None, joint_names=None,
                                                 qpos_names=None), OK),
        ("one frame", _npz_with(walk, qpos=q[:1]), ANY),
        ("quaternion not unit", _npz_with(walk, qpos=_qpos_with(q, slice(None), 3, 2.0)), ANY),
    ]  # fmt: skip


MOTION_CONSUMERS = ("render", "synth", "torques", "export", "plot", "ica fit", "view")
"""Verbs that also get the crafted motions that are most likely to break the maths."""
MOTION_HARD = ("a hinge at 1e300 rad", "fps 1e300", "zero quaternion", "root at 1e300 m",
               "a hinge NaN", "fps 0", "qpos of strings")  # fmt: skip


def crafted_motion_cases(s: _Suite) -> None:
    """Crafted motions to ``info`` (all) and the hardest to every other motion verb."""
    for name, content, expect in crafted_motions(s.fx.read("walk")):
        files = (("m.npz", content),)
        s.add("info", f"motion: {name}", s.argv("info", motion=d("m.npz")), expect, files=files,
              quick=name in ("qpos of strings", "a hinge at 1e300 rad", "fps 1e300", "an extra key (valid)"))  # fmt: skip
        if name not in MOTION_HARD:
            continue
        for verb in MOTION_CONSUMERS:
            s.add(verb, f"motion: {name}", s.argv(verb, motion=d("m.npz")), expect, files=files,
                  quick=name == "a hinge at 1e300 rad" and verb in ("render", "torques"))  # fmt: skip
    for name in ("fps 1e300", "a hinge NaN"):
        content = dict((n, c) for n, c, _ in crafted_motions(s.fx.read("walk")))[name]
        s.add("evaluate", f"truth: {name}", s.argv("evaluate", truth=d("t.npz")),
              files=(("t.npz", content),))  # fmt: skip
        s.add("ica edit", f"motion: {name}", s.argv("ica edit", motion=d("m.npz")),
              files=(("m.npz", content),))  # fmt: skip


def _bvh_replace(text: str, old: str, new: str, count: int = 1) -> bytes:
    if old not in text:
        raise ValueError(f"{old!r} not in the BVH")
    return text.replace(old, new, count).encode()


def _bvh_frame_value(text: str, value: str, frame: int = 0) -> bytes:
    head, motion = text.split("MOTION", 1)
    lines = motion.split("\n")
    first = next(i for i, line in enumerate(lines) if line.startswith("Frame Time")) + 1 + frame
    vals = lines[first].split()
    vals[len(vals) // 2] = value
    lines[first] = " ".join(vals)
    return (head + "MOTION" + "\n".join(lines)).encode()


def _deep_bvh(depth: int) -> bytes:
    body = "".join(f"JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
                   for i in range(depth))  # fmt: skip
    text = ("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition "
            "Zrotation Xrotation Yrotation\n" + body + "}\n" * depth + "}\nMOTION\nFrames: 1\n"
            "Frame Time: 0.033\n" + " ".join(["0"] * (6 + 3 * depth)) + "\n")  # fmt: skip
    return text.encode()


def crafted_bvhs(bvh: bytes) -> list[tuple[str, bytes, str]]:
    """BVH files with one thing wrong (and valid variants: CRLF, a BOM, tabs)."""
    t = bvh.decode()
    ft = re.search(r"Frame Time:\s*(\S+)", t).group(0)  # type: ignore[union-attr]
    fr = re.search(r"Frames:\s*(\d+)", t).group(0)  # type: ignore[union-attr]
    motion_at = t.index("MOTION")
    return [
        ("Frame Time 1e-300", _bvh_replace(t, ft, "Frame Time: 1e-300"), REFUSE),
        ("Frame Time 0", _bvh_replace(t, ft, "Frame Time: 0"), REFUSE),
        ("Frame Time -0.033", _bvh_replace(t, ft, "Frame Time: -0.033"), REFUSE),
        ("Frame Time nan", _bvh_replace(t, ft, "Frame Time: nan"), REFUSE),
        ("Frame Time inf", _bvh_replace(t, ft, "Frame Time: inf"), REFUSE),
        ("Frame Time 1e300", _bvh_replace(t, ft, "Frame Time: 1e300"), REFUSE),
        ("Frame Time text", _bvh_replace(t, ft, "Frame Time: fast"), REFUSE),
        ("Frames 0", _bvh_replace(t, fr, "Frames: 0"), REFUSE),
        ("Frames 1000000000", _bvh_replace(t, fr, "Frames: 1000000000"), REFUSE),
        ("Frames 10**30", _bvh_replace(t, fr, f"Frames: {10**30}"), REFUSE),
        ("Frames -1", _bvh_replace(t, fr, "Frames: -1"), REFUSE),
        ("a channel value NaN", _bvh_frame_value(t, "nan"), REFUSE),
        ("a channel value inf", _bvh_frame_value(t, "inf"), REFUSE),
        ("a channel value 1e300", _bvh_frame_value(t, "1e300"), REFUSE),
        ("a channel value text", _bvh_frame_value(t, "x"), REFUSE),
        ("a frame one value short", _bvh_frame_value(t, "", 3), REFUSE),
        ("CHANNELS 7", _bvh_replace(t, "CHANNELS 6", "CHANNELS 7"), REFUSE),
        ("CHANNELS 1000000000", _bvh_replace(t, "CHANNELS 6", "CHANNELS 1000000000"), REFUSE),
        ("an unknown channel", _bvh_replace(t, "Zrotation", "Wrotation"), REFUSE),
        ("an OFFSET NaN", _bvh_replace(t, "OFFSET", "OFFSET nan", 2).replace(b"OFFSET nan", b"OFFSET", 1), REFUSE),
        ("a brace missing", (t[:motion_at].rstrip().rstrip("}") + "\n" + t[motion_at:]).encode(), REFUSE),
        ("no ROOT", _bvh_replace(t, "ROOT", "RUT"), REFUSE),
        ("a joint name twice", _bvh_replace(t, "LeftUpLeg", "RightUpLeg"), REFUSE),
        ("5000 nested joints", _deep_bvh(5000), REFUSE),
        ("the hierarchy only", t[:motion_at].encode(), REFUSE),
        ("every OFFSET zero", re.sub(r"OFFSET[^\n]*", "OFFSET 0 0 0", t).encode(), REFUSE),
        ("CRLF line ends (valid)", t.replace("\n", "\r\n").encode(), OK),
        ("a byte-order mark (valid)", b"\xef\xbb\xbf" + bvh, OK),
        ("tabs for spaces (valid)", t.replace(" ", "\t").encode(), OK),
        ("one frame", (t[: t.index(fr)] + "Frames: 1\n" + ft + "\n" + t.split(ft, 1)[1].strip().split("\n")[0] + "\n").encode(), ANY),
    ]  # fmt: skip


def crafted_bvh_cases(s: _Suite) -> None:
    """Crafted BVH files to ``import`` (all) and a few to ``info`` and ``render``."""
    bvh = (MOTIONS / "deepmimic_walk.bvh").read_bytes()
    for name, content, expect in crafted_bvhs(bvh):
        files = (("clip.bvh", content),)
        quick = name in ("Frame Time 1e-300", "Frames 1000000000", "a channel value NaN",
                         "CRLF line ends (valid)", "5000 nested joints")  # fmt: skip
        s.add("import", f"bvh: {name}", s.argv("import", input=d("clip.bvh")), expect,
              files=files, quick=quick)  # fmt: skip
        if name in ("Frame Time 1e-300", "a channel value 1e300", "Frames 0", "CRLF line ends (valid)"):
            s.add("info", f"bvh: {name}", s.argv("info", motion=d("clip.bvh")), expect, files=files)
            s.add("render", f"bvh: {name}", s.argv("render", motion=d("clip.bvh")), expect, files=files)


def _amc_frames(amc: str) -> tuple[str, list[str]]:
    parts = re.split(r"(?m)^(?=\d+\s*$)", amc)
    return parts[0], parts[1:]


def crafted_acclaim(amc: bytes, asf: bytes) -> list[tuple[str, str, bytes, str]]:
    """(name, which file, content, expectation) for ASF/AMC pairs with one thing wrong."""
    text = amc.decode()
    head, frames = _amc_frames(text)
    a = asf.decode()
    cut = text.index(frames[-1]) + len(frames[-1]) // 2
    missing_bone = frames[3].split("\n")
    del missing_bone[4]
    unknown = frames[2].replace("lfemur", "lfemurx", 1)
    return [
        ("truncated AMC (mid frame)", "amc", text[:cut].encode(), REFUSE),
        ("AMC value NaN", "amc", re.sub(r"(?m)^(ltibia) \S+", r"\1 nan", text, count=1).encode(), REFUSE),
        ("AMC value 1e300", "amc", re.sub(r"(?m)^(ltibia) \S+", r"\1 1e300", text, count=1).encode(), REFUSE),
        ("AMC value inf", "amc", re.sub(r"(?m)^(rtibia) \S+", r"\1 inf", text, count=1).encode(), REFUSE),
        ("AMC unknown bone", "amc", (head + "".join(frames[:2]) + unknown + "".join(frames[3:])).encode(), REFUSE),
        ("AMC a bone missing in a frame", "amc", (head + "".join(frames[:3]) + "\n".join(missing_bone) + "".join(frames[4:])).encode(), REFUSE),
        ("AMC a bone with too few values", "amc", re.sub(r"(?m)^(lfemur) \S+ ", r"\1 ", text, count=1).encode(), REFUSE),
        ("AMC header only", "amc", head.encode(), REFUSE),
        ("AMC frames out of order", "amc", (head + frames[1] + frames[0] + "".join(frames[2:])).encode(), ANY),
        ("ASF length NaN", "asf", re.sub(r"length \S+", "length nan", a, count=2).encode(), REFUSE),
        ("ASF direction zero", "asf", re.sub(r"direction [^\n]+", "direction 0 0 0", a, count=3).encode(), REFUSE),
        ("ASF direction 1e300", "asf", re.sub(r"direction [^\n]+", "direction 1e300 0 0", a, count=2).encode(), REFUSE),
        ("ASF hierarchy names an unknown bone", "asf", a.replace("root lhipjoint", "root lhipjointx", 1).encode(), REFUSE),
        ("ASF no bonedata", "asf", re.sub(r"(?s):bonedata.*?:hierarchy", ":hierarchy", a).encode(), REFUSE),
        ("ASF dof with 50 rx", "asf", a.replace("dof rx ry rz", "dof " + "rx " * 50, 1).encode(), REFUSE),
    ]  # fmt: skip


def crafted_acclaim_cases(s: _Suite) -> None:
    """Crafted ASF/AMC pairs to ``import``, and an AMC with no skeleton beside it."""
    for name, which, content, expect in crafted_acclaim(s.fx.read("amc"), s.fx.read("asf")):
        if which == "amc":
            files = (("clip.amc", content),)
            argv = s.argv("import", input=d("clip.amc"), asf=str(s.fx.asf))
        else:
            files = (("clip.asf", content),)
            argv = s.argv("import", input=str(s.fx.amc), asf=d("clip.asf"))
        s.add("import", f"acclaim: {name}", argv, expect, files=files,
              quick=name in ("truncated AMC (mid frame)", "ASF length NaN"))  # fmt: skip
    s.add("import", "acclaim: AMC without an ASF beside it", s.argv("import", input=d("clip.amc")),
          files=(("clip.amc", s.fx.read("amc")),), quick=True)  # fmt: skip
    s.add("info", "acclaim: AMC without an ASF beside it", s.argv("info", motion=d("clip.amc")),
          files=(("clip.amc", s.fx.read("amc")),))  # fmt: skip
