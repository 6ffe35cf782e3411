"""Cases of crafted pose files (keyframes, storyboards), cameras, calibrations (Pose2Sim
TOML, OpenCV YAML), ICA files and landmark files, each with one thing wrong."""

from __future__ import annotations

import io
import json
import re

import numpy as np

from benchmarks.fuzz.cases_common import (
    _DROP,
    DEEP_JSON,
    _json_bytes,
    _npz_arrays,
    _npz_with,
    _Suite,
    _with,
)
from benchmarks.fuzz.paths import CAM01_VIDEO, POSE2SIM_TOML, SPORTS_VIDEO
from benchmarks.fuzz.rules import ANY, OK, REFUSE, d


def crafted_pose_files(doc: dict, video_frames: int) -> list[tuple[str, bytes, str]]:
    """Pose files (keyframes or storyboards) with one thing wrong: huge or non-finite
    numbers, bad frames, heights and weights, foreign formats, deep nesting."""
    last = len(doc["poses"]) - 1
    p0 = doc["poses"][0]
    quat_nan = _with(doc, ("poses", 0, "root_quat_wxyz"), [1.0, 0.0, 0.0, 0.0])
    quat_nan["poses"][0]["root_orientation_deg"] = [float("nan"), 0.0, 0.0]
    many = _with(doc, ("poses", last, "frame"), 10**8)
    joint = next(iter(p0.get("joints_deg", {"hip_l_y": 0.0})))
    return [
        ("fps 0", _json_bytes(_with(doc, ("fps",), 0)), REFUSE),
        ("fps NaN", _json_bytes(_with(doc, ("fps",), float("nan"))), REFUSE),
        ("fps -30", _json_bytes(_with(doc, ("fps",), -30)), REFUSE),
        ("fps 1e300", _json_bytes(_with(doc, ("fps",), 1e300)), REFUSE),
        ("fps a string", _json_bytes(_with(doc, ("fps",), "30")), REFUSE),
        ("a pose at frame 10**8", _json_bytes(many), REFUSE),
        ("a frame 10**30", _json_bytes(_with(doc, ("poses", last, "frame"), 10**30)), REFUSE),
        ("a frame 1.5", _json_bytes(_with(doc, ("poses", 1, "frame"), 1.5)), REFUSE),
        ("a frame as a string", _json_bytes(_with(doc, ("poses", 1, "frame"), "4")), REFUSE),
        ("a negative frame", _json_bytes(_with(doc, ("poses", 0, "frame"), -1)), REFUSE),
        ("frames not increasing", _json_bytes(_with(doc, ("poses", 1, "frame"), 0)), REFUSE),
        ("a joint at 10**30 deg", _json_bytes(_with(doc, ("poses", 0, "joints_deg", joint), 10**30)), REFUSE),
        ("a joint at 1e300 deg", _json_bytes(_with(doc, ("poses", 0, "joints_deg", joint), 1e300)), REFUSE),
        ("a joint NaN", _json_bytes(_with(doc, ("poses", 0, "joints_deg", joint), float("nan"))), REFUSE),
        ("a joint as a string", _json_bytes(_with(doc, ("poses", 0, "joints_deg", joint), "10")), REFUSE),
        ("an unknown hinge", _json_bytes(_with(doc, ("poses", 0, "joints_deg", "tail_x"), 3.0)), REFUSE),
        ("an unknown field", _json_bytes(_with(doc, ("poses", 0, "speed"), 1.0)), REFUSE),
        ("root position 1e300", _json_bytes(_with(doc, ("poses", 0, "root_position_m"), [1e300, 0, 0.9])), REFUSE),
        ("root position of 2 numbers", _json_bytes(_with(doc, ("poses", 0, "root_position_m"), [0, 0.9])), REFUSE),
        ("NaN root_orientation_deg beside root_quat_wxyz", _json_bytes(quat_nan), REFUSE),
        ("a zero root_quat_wxyz", _json_bytes(_with(doc, ("poses", 0, "root_quat_wxyz"), [0, 0, 0, 0])), REFUSE),
        # a direction: scaled to unit length it is a rotation (90 deg about x), so either way
        ("root_quat_wxyz 1e300", _json_bytes(_with(doc, ("poses", 0, "root_quat_wxyz"), [1e300, 1e300, 0, 0])), ANY),
        ("weight 0", _json_bytes(_with(doc, ("poses", 0, "weight"), 0)), REFUSE),
        ("weight -1", _json_bytes(_with(doc, ("poses", 0, "weight"), -1)), REFUSE),
        ("weight 1e300", _json_bytes(_with(doc, ("poses", 0, "weight"), 1e300)), ANY),
        ("height_m NaN", _json_bytes(_with(doc, ("height_m",), float("nan"))), REFUSE),
        ("height_m -1.7", _json_bytes(_with(doc, ("height_m",), -1.7)), REFUSE),
        ("height_m a string", _json_bytes(_with(doc, ("height_m",), "tall")), REFUSE),
        ("height_m 1e300", _json_bytes(_with(doc, ("height_m",), 1e300)), REFUSE),
        ("a foreign format field", _json_bytes(_with(doc, ("format",), "hitogata-camera")), REFUSE),
        ("no poses", _json_bytes(_with(doc, ("poses",), [])), REFUSE),
        ("poses not a list", _json_bytes(_with(doc, ("poses",), {"0": p0})), REFUSE),
        ("a pose not an object", _json_bytes(_with(doc, ("poses", 0), [0, 1])), REFUSE),
        ("the top level a list", _json_bytes([doc]), REFUSE),
        ("JSON nested 100000 deep", DEEP_JSON, REFUSE),
        ("poses nested 100000 deep", b'{"poses": ' + DEEP_JSON + b"}", REFUSE),
        ("a number 1e400", re.sub(r'"fps": [^,}]+', '"fps": 1e400', json.dumps(doc), count=1).encode(), REFUSE),
        ("an integer of 5000 digits", json.dumps(doc).replace('"frame": 0', '"frame": ' + "9" * 5000, 1).encode(), REFUSE),
        ("invalid UTF-8", json.dumps(doc).replace('"poses"', '"poses\udcff"', 1).encode(errors="surrogateescape"), REFUSE),
        ("a byte-order mark", b"\xef\xbb\xbf" + _json_bytes(doc), ANY),
        ("'keyframes' for 'poses' (valid)", _json_bytes({("keyframes" if k == "poses" else k): v for k, v in doc.items()}), OK),
        ("a unicode comment (valid)", _json_bytes(_with(doc, ("poses", 0, "comment"), "歩く — ok ✓")), OK),
        (f"a pose at frame {video_frames} (beyond the end)", _json_bytes(_with(doc, ("poses", last, "frame"), video_frames)), ANY),
    ]  # fmt: skip


def crafted_keyframe_cases(s: _Suite) -> None:
    """Crafted keyframe files to ``estimate`` (spline), and what keyframes alone must have."""
    doc = json.loads(s.fx.read("keys"))
    for name, content, expect in crafted_pose_files(doc, 9):
        if name.startswith("a pose at frame 9"):
            expect = REFUSE  # keyframes must lie inside the video
        s.add("estimate", f"keyframes: {name}", s.argv("estimate", keyframes=d("k.json")), expect,
              files=(("k.json", content),),
              quick=name in ("fps 0", "a pose at frame 10**8", "NaN root_orientation_deg beside root_quat_wxyz",
                             "JSON nested 100000 deep", "height_m NaN"))  # fmt: skip
    one = _with(doc, ("poses",), doc["poses"][:1])
    no_root = _with(doc, ("poses", 1, "root_position_m"), _DROP)
    fps30 = _with(doc, ("fps",), 30)
    for name, d_, expect in (("one keyframe", one, REFUSE), ("a keyframe without a root", no_root, REFUSE),
                             ("fps 30 for a 10 fps video", fps30, ANY)):  # fmt: skip
        s.add("estimate", f"keyframes: {name}", s.argv("estimate", keyframes=d("k.json")), expect,
              files=(("k.json", _json_bytes(d_)),), quick=name == "one keyframe")  # fmt: skip


def crafted_story_cases(s: _Suite) -> None:
    """Crafted storyboards to ``interpolate`` in joint space (all) and through the ICA."""
    doc = json.loads(s.fx.read("story"))
    through_ica = ("fps 0", "a pose at frame 10**8", "height_m NaN", "a joint at 1e300 deg")
    for name, content, expect in crafted_pose_files(doc, 10**6):
        if name.startswith("a pose at frame 1000000"):
            continue
        files = (("sb.json", content),)
        s.add("interpolate", f"storyboard: {name}", s.argv("interpolate", story=d("sb.json")),
              expect, files=files,
              quick=name in ("fps 0", "a pose at frame 10**8", "height_m a string",
                             "NaN root_orientation_deg beside root_quat_wxyz", "a unicode comment (valid)"))  # fmt: skip
        if name in through_ica:
            s.add("interpolate", f"storyboard through the ICA: {name}",
                  s.argv("interpolate", story=d("sb.json"), ica=str(s.fx.ica), mode="subspace"),
                  expect, files=files)  # fmt: skip
    rootless = {"format": "hitogata-poses", "fps": 30,
                "poses": [{"frame": 0, "joints_deg": {"knee_l_y": 30}}, {"frame": 8}]}  # fmt: skip
    s.add("interpolate", "storyboard: no roots at all (valid)", s.argv("interpolate", story=d("sb.json")),
          OK, files=(("sb.json", _json_bytes(rootless)),))  # fmt: skip
    single = _with(doc, ("poses",), doc["poses"][:1])
    s.add("interpolate", "storyboard: a single pose", s.argv("interpolate", story=d("sb.json")), ANY,
          files=(("sb.json", _json_bytes(single)),))  # fmt: skip
    s.add("interpolate", "--mode subspace without --ica", s.argv("interpolate", mode="subspace"),
          quick=True)  # fmt: skip


def crafted_cameras(doc: dict) -> list[tuple[str, bytes, str]]:
    """Camera files with one thing wrong (and valid variants: a field of view, look_at)."""
    pos = doc["position"]
    rot2 = [[2 * v for v in row] for row in doc["rotation"]]
    fovy = {k: v for k, v in doc.items() if k not in ("fx", "fy", "cx", "cy")}
    look = {k: v for k, v in doc.items() if k != "rotation"}
    c = _json_bytes
    return [
        ("width 0", c(_with(doc, ("width",), 0)), REFUSE),
        ("width -64", c(_with(doc, ("width",), -64)), REFUSE),
        ("width 10**9", c(_with(doc, ("width",), 10**9)), REFUSE),
        ("width 10**30", c(_with(doc, ("width",), 10**30)), REFUSE),
        ("width 64.5", c(_with(doc, ("width",), 64.5)), REFUSE),
        ("width a string", c(_with(doc, ("width",), "64")), REFUSE),
        ("height 0", c(_with(doc, ("height",), 0)), REFUSE),
        ("4000x3000, over the render buffer", c(_with(_with(doc, ("width",), 4000), ("height",), 3000)), REFUSE),
        ("fx 0", c(_with(doc, ("fx",), 0)), REFUSE),
        ("fx -58", c(_with(doc, ("fx",), -58)), REFUSE),
        ("fx NaN", c(_with(doc, ("fx",), float("nan"))), REFUSE),
        ("fx 1e300", c(_with(doc, ("fx",), 1e300)), REFUSE),
        ("fx 1e-300", c(_with(doc, ("fx",), 1e-300)), REFUSE),
        ("cx NaN", c(_with(doc, ("cx",), float("nan"))), REFUSE),
        ("cy inf", c(_with(doc, ("cy",), float("inf"))), REFUSE),
        ("cx 1e300", c(_with(doc, ("cx",), 1e300)), REFUSE),
        ("position NaN", c(_with(doc, ("position", 0), float("nan"))), REFUSE),
        ("position 1e300", c(_with(doc, ("position", 0), 1e300)), REFUSE),
        ("position of 2 numbers", c(_with(doc, ("position",), pos[:2])), REFUSE),
        ("no position", c(_with(doc, ("position",), _DROP)), REFUSE),
        ("rotation NaN", c(_with(doc, ("rotation", 1, 1), float("nan"))), REFUSE),
        ("rotation not orthonormal", c(_with(doc, ("rotation",), rot2)), REFUSE),
        ("rotation 2x2", c(_with(doc, ("rotation",), [[1, 0], [0, 1]])), REFUSE),
        ("rotation a mirror", c(_with(doc, ("rotation",), [[-1, 0, 0], [0, 1, 0], [0, 0, 1]])), REFUSE),
        ("distortion coefficient 1e30", c(_with(doc, ("distortion",), [1e30, 0, 0, 0])), REFUSE),
        ("distortion of 3 coefficients", c(_with(doc, ("distortion",), [0.1, 0, 0])), REFUSE),
        ("distortion NaN", c(_with(doc, ("distortion",), [float("nan"), 0, 0, 0, 0])), REFUSE),
        ("distortion strings", c(_with(doc, ("distortion",), ["a", "b", "c", "d"])), REFUSE),
        ("fovy_deg 0", c(_with(fovy, ("fovy_deg",), 0)), REFUSE),
        ("fovy_deg 180", c(_with(fovy, ("fovy_deg",), 180)), REFUSE),
        ("fovy_deg NaN", c(_with(fovy, ("fovy_deg",), float("nan"))), REFUSE),
        ("look_at at the position", c(_with(look, ("look_at",), pos)), REFUSE),
        ("up along the view", c(_with(_with(look, ("look_at",), [pos[0], pos[1], pos[2] - 1]), ("up",), [0, 0, 1])), REFUSE),
        ("a foreign format field", c(_with(doc, ("format",), "hitogata-poses")), REFUSE),
        ("the top level a list", c([doc]), REFUSE),
        ("JSON nested 100000 deep", DEEP_JSON, REFUSE),
        ("fovy_deg 50 (valid)", c(_with(fovy, ("fovy_deg",), 50)), OK),
        ("look_at and up (valid)", c(_with(look, ("look_at",), [0, 0, 0.9])), OK),
        ("small distortion (valid)", c(_with(doc, ("distortion",), [0.01, 0, 0, 0, 0])), OK),
    ]  # fmt: skip


CAMERA_CONSUMERS = ("synth", "estimate", "view")
CAMERA_HARD = ("width 0", "fx NaN", "distortion coefficient 1e30", "rotation not orthonormal",
               "4000x3000, over the render buffer", "look_at at the position")  # fmt: skip


def crafted_camera_cases(s: _Suite) -> None:
    """Crafted cameras to ``render`` (all) and the hardest to synth, estimate and view."""
    doc = json.loads(s.fx.read("syn_camera"))
    for name, content, expect in crafted_cameras(doc):
        files = (("c.json", content),)
        s.add("render", f"camera: {name}", s.argv("render", camera=d("c.json")), expect,
              files=files, quick=name in ("width 0", "distortion coefficient 1e30", "fx NaN",
                                          "fovy_deg 50 (valid)"))  # fmt: skip
        if name in CAMERA_HARD:
            for verb in CAMERA_CONSUMERS:
                s.add(verb, f"camera: {name}", s.argv(verb, camera=d("c.json")), expect,
                      files=files, quick=verb == "estimate" and name == "distortion coefficient 1e30")  # fmt: skip
    cam = json.loads(s.fx.read("cam"))
    for name, value in (("distortion coefficient 1e30", [1e30, 0, 0, 0]), ("fx NaN", None)):
        bad = _with(cam, ("distortion",), value) if value else _with(cam, ("fx",), float("nan"))
        s.add("keyframes", f"camera: {name}", s.argv("keyframes", camera=d("c.json")),
              files=(("c.json", _json_bytes(bad)),))  # fmt: skip


def _toml_sub(text: str, pattern: str, repl: str, count: int = 1) -> bytes:
    out, n = re.subn(pattern, repl, text, count=count)
    if not n:
        raise ValueError(f"{pattern!r} not in the calibration")
    return out.encode()


def crafted_tomls(text: str) -> list[tuple[str, bytes, str]]:
    """Pose2Sim calibrations whose camera ``cam01`` has one thing wrong."""
    t = text
    return [
        ("matrix NaN", _toml_sub(t, r"\[ 1681\.244873046875", "[ nan"), REFUSE),
        ("matrix focal 0", _toml_sub(t, r"\[ 1681\.244873046875", "[ 0.0"), REFUSE),
        ("matrix focal 1e300", _toml_sub(t, r"\[ 1681\.244873046875", "[ 1e300"), REFUSE),
        ("matrix 2x2", _toml_sub(t, r"matrix = [^\n]+", "matrix = [ [ 1.0, 0.0], [ 0.0, 1.0]]"), REFUSE),
        ("matrix of strings", _toml_sub(t, r"matrix = [^\n]+", 'matrix = [ ["a", "b", "c"], ["d", "e", "f"], ["g", "h", "i"]]'), REFUSE),
        ("size 0", _toml_sub(t, r"size = [^\n]+", "size = [ 0.0, 0.0]"), REFUSE),
        ("size negative", _toml_sub(t, r"size = [^\n]+", "size = [ -1080.0, 1920.0]"), REFUSE),
        ("size 1e9", _toml_sub(t, r"size = [^\n]+", "size = [ 1e9, 1e9]"), REFUSE),
        ("size fractional", _toml_sub(t, r"size = [^\n]+", "size = [ 1080.5, 1920.0]"), REFUSE),
        ("distortion coefficient 1e30", _toml_sub(t, r"distortions = [^\n]+", "distortions = [ 1e30, 0.0, 0.0, 0.0]"), REFUSE),
        ("distortion of 3 coefficients", _toml_sub(t, r"distortions = [^\n]+", "distortions = [ 0.1, 0.0, 0.0]"), REFUSE),
        ("distortion NaN", _toml_sub(t, r"distortions = [^\n]+", "distortions = [ nan, 0.0, 0.0, 0.0]"), REFUSE),
        ("rotation NaN", _toml_sub(t, r"rotation = \[ \S+", "rotation = [ nan,"), REFUSE),
        ("rotation inf", _toml_sub(t, r"rotation = \[ \S+", "rotation = [ inf,"), REFUSE),
        ("rotation of 2 values", _toml_sub(t, r"rotation = [^\n]+", "rotation = [ 1.0, 2.0]"), REFUSE),
        ("translation 1e300", _toml_sub(t, r"translation = \[ \S+", "translation = [ 1e300,"), REFUSE),
        ("translation a string", _toml_sub(t, r"translation = [^\n]+", 'translation = "here"'), REFUSE),
        ("fisheye", _toml_sub(t, r"fisheye = false", "fisheye = true"), REFUSE),
        ("no matrix", re.sub(r"matrix = [^\n]+\n", "", t).encode(), REFUSE),
        ("not TOML", _toml_sub(t, r"\[cam01\]", "[[cam01"), REFUSE),
        ("a unicode name (valid)", _toml_sub(t, r'name = "cam01"', 'name = "cam01 カメラ"'), OK),
    ]  # fmt: skip


def crafted_yamls(text: str) -> list[tuple[str, bytes, str]]:
    """OpenCV YAML calibrations with one thing wrong."""
    t = text
    return [
        ("matrix NaN", _toml_sub(t, r"data: \[ 1500\.", "data: [ .NaN"), REFUSE),
        ("matrix focal 1e300", _toml_sub(t, r"data: \[ 1500\.", "data: [ 1e300"), REFUSE),
        ("matrix rows 2", _toml_sub(t, r"rows: 3", "rows: 2"), REFUSE),
        ("matrix of 4 values", _toml_sub(t, r"data: \[ 1500\.[^\]]+\]", "data: [ 1., 2., 3., 4. ]"), REFUSE),
        ("distortion coefficient 1e30", _toml_sub(t, r"data: \[ 0\.05", "data: [ 1e30"), REFUSE),
        ("distortion of 3 coefficients", _toml_sub(t, r"cols: 5\n(\s+)dt: d\n(\s+)data: [^\n]+", "cols: 3\n\\1dt: d\n\\2data: [ 0.1, 0., 0. ]"), REFUSE),
        ("no camera matrix", re.sub(r"camera_matrix:.*?data: [^\n]+\n", "", t, flags=re.S).encode(), REFUSE),
        ("image width 0", _toml_sub(t, r"image_width: 1920", "image_width: 0"), REFUSE),
        ("image width 10**30", _toml_sub(t, r"image_width: 1920", f"image_width: {10**30}"), REFUSE),
        ("rvec NaN", _toml_sub(t, r"rvec: \[ 1\.2", "rvec: [ .NaN"), REFUSE),
        ("tvec 1e300", _toml_sub(t, r"tvec: \[ 0\.1", "tvec: [ 1e300"), REFUSE),
        ("not YAML", b"%YAML:1.0\n---\ncamera_matrix: [ [ \n", REFUSE),
    ]  # fmt: skip


def crafted_calibration_cases(s: _Suite) -> None:
    """Crafted TOML and YAML calibrations to ``camera``, and --name trouble."""
    toml = POSE2SIM_TOML.read_text()
    for name, content, expect in crafted_tomls(toml):
        cam = "cam01 カメラ" if "unicode" in name else "cam01"
        s.add("camera", f"toml: {name}", s.argv("camera", calib=d("Calib.toml"), name=cam), expect,
              files=(("Calib.toml", content),),
              quick=name in ("matrix NaN", "distortion coefficient 1e30", "fisheye"))  # fmt: skip
    for name, content, expect in crafted_yamls(s.fx.read("yaml").decode()):
        s.add("camera", f"yaml: {name}", s.argv("camera", calib=d("cam.yml"), name=None), expect,
              files=(("cam.yml", content),), quick=name == "matrix NaN")  # fmt: skip
    s.add("camera", "toml: several cameras, no --name", s.argv("camera", name=None), quick=True)
    s.add("camera", "toml: --name of no camera", s.argv("camera", name="cam99"))
    s.add("camera", "toml: --name metadata", s.argv("camera", name="metadata"))
    s.add("camera", "--video of another size", s.argv("camera", video=str(CAM01_VIDEO)))
    s.add("camera", "--video of another size after --scale 0.25",
          s.argv("camera", ("--scale", "0.25"), video=str(CAM01_VIDEO)))  # fmt: skip


def crafted_icas(ica: bytes) -> list[tuple[str, bytes, str]]:
    """ICA files with one thing wrong."""
    a = _npz_arrays(ica)
    names = a["signal_names"]
    odd = np.array([f"foo_{i}" for i in range(len(names))])
    swapped = names.copy()
    swapped[[0, 1]] = swapped[[1, 0]]
    return [
        ("signal names no motion has", _npz_with(ica, signal_names=odd), REFUSE),
        ("signal names one short", _npz_with(ica, signal_names=names[:-1]), REFUSE),
        ("signal names reordered", _npz_with(ica, signal_names=swapped), ANY),
        ("basis NaN", _npz_with(ica, basis=np.full_like(a["basis"], np.nan)), REFUSE),
        ("basis 1e300", _npz_with(ica, basis=a["basis"] * 1e300), REFUSE),
        ("mean inf", _npz_with(ica, mean=np.full_like(a["mean"], np.inf)), REFUSE),
        ("mean of the wrong length", _npz_with(ica, mean=a["mean"][:5]), REFUSE),
        ("unmixing of the wrong shape", _npz_with(ica, unmixing=a["unmixing"].T), REFUSE),
        ("eigenvalues negative", _npz_with(ica, eigenvalues=-a["eigenvalues"]), REFUSE),
        ("a foreign format field", _npz_with(ica, format=np.str_("hitogata-motion")), REFUSE),
        ("version 99", _npz_with(ica, version=np.int64(99)), REFUSE),
        ("fps 0", _npz_with(ica, fps=np.float64(0)), REFUSE),
        ("fps 1e300", _npz_with(ica, fps=np.float64(1e300)), REFUSE),
        ("no basis", _npz_with(ica, basis=None), REFUSE),
        ("train signals NaN", _npz_with(ica, train_signals=np.full_like(a["train_signals"], np.nan)), REFUSE),
        ("strings for the basis", _npz_with(ica, basis=a["basis"].astype(str)), REFUSE),
    ]  # fmt: skip


def crafted_ica_cases(s: _Suite) -> None:
    """Crafted ICA files to ``ica isolate`` (all) and to edit, plot and interpolate;
    ``ica fit`` on motions that cannot be fitted."""
    for name, content, expect in crafted_icas(s.fx.read("ica")):
        files = (("i.npz", content),)
        s.add("ica isolate", f"ica: {name}", s.argv("ica isolate", ica=d("i.npz")), expect,
              files=files, quick=name in ("signal names no motion has", "basis NaN"))  # fmt: skip
        if name in ("signal names no motion has", "basis NaN", "fps 0", "mean inf"):
            s.add("ica edit", f"ica: {name}", s.argv("ica edit", ica=d("i.npz")), expect, files=files,
                  quick=name == "signal names no motion has")  # fmt: skip
            s.add("ica plot", f"ica: {name}", s.argv("ica plot", ica=d("i.npz")), expect, files=files)
            s.add("interpolate", f"ica: {name}",
                  s.argv("interpolate", ica=d("i.npz"), mode="subspace"), expect, files=files)  # fmt: skip
    fx = s.fx
    s.add("ica fit", "a motion that does not move", s.argv("ica fit", motion=str(fx.still)), quick=True)
    s.add("ica fit", "9 frames for 30 signals", s.argv("ica fit", motion=str(fx.short)))
    s.add("ica fit", "two motions of different bodies", s.argv("ica fit", (str(fx.tall),)))
    s.add("ica fit", "the same motion twice", s.argv("ica fit", (str(fx.walk),)), ANY)
    s.add("ica fit", "--root-height --root-tilt (valid)", s.argv("ica fit", ("--root-height", "--root-tilt")), OK)
    s.add("ica isolate", "a motion of another body", s.argv("ica isolate", motion=str(fx.tall)), ANY)
    s.add("ica edit", "--replace of 5 numbers", s.argv("ica edit", replace=f"1={d('c.txt')}"),
          files=(("c.txt", b"1\n2\n3\n4\n5\n"),), quick=True)  # fmt: skip
    n = 39
    nan_curve = "\n".join(["0.5"] * (n - 1) + ["nan"]).encode()
    s.add("ica edit", "--replace with a NaN", s.argv("ica edit", replace=f"1={d('c.txt')}"),
          files=(("c.txt", nan_curve),))  # fmt: skip
    s.add("ica edit", "--replace with 1e300", s.argv("ica edit", replace=f"1={d('c.txt')}"),
          files=(("c.txt", nan_curve.replace(b"nan", b"1e300")),))  # fmt: skip
    s.add("ica edit", "--replace 9=FILE (no component 9)", s.argv("ica edit", replace=f"9={fx.curve}"))
    s.add("ica edit", "--replace of the right length (valid)", s.argv("ica edit", replace=f"1={fx.curve}"), OK)
    s.add("ica edit", "--replace as .npy (valid)", s.argv("ica edit", replace=f"1={d('c.npy')}"), OK,
          files=(("c.npy", _npy(np.sin(np.arange(n) / 5.0))),))  # fmt: skip
    s.add("ica edit", "--replace as a pickled .npy", s.argv("ica edit", replace=f"1={d('c.npy')}"),
          files=(("c.npy", _npy(np.array([None] * n, dtype=object))),))  # fmt: skip


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=True)
    return buf.getvalue()


def crafted_landmarks(lm: bytes) -> list[tuple[str, bytes, str]]:
    """Landmark files with one thing wrong."""
    a = _npz_arrays(lm)
    pts = a["landmarks"].copy()
    pts[0, 5, 0] = np.nan
    nobody = {k: np.full_like(a[k], np.nan) for k in ("landmarks", "z", "confidence", "presence", "world")}
    return [
        ("NaN where the person was detected", _npz_with(lm, landmarks=pts), REFUSE),
        ("confidence 2", _npz_with(lm, confidence=np.full_like(a["confidence"], 2.0)), REFUSE),
        ("pixels 1e300", _npz_with(lm, landmarks=a["landmarks"] * 1e300), REFUSE),
        ("fps 0", _npz_with(lm, fps=np.float64(0)), REFUSE),
        ("image size 0", _npz_with(lm, image_size=np.array([0, 0])), REFUSE),
        ("nobody detected", _npz_with(lm, detected=np.zeros_like(a["detected"]), **nobody), REFUSE),
        ("format version 99", _npz_with(lm, format_version=np.int64(99)), REFUSE),
        ("mask of floats", _npz_with(lm, mask=a["mask"].astype(np.float32)), REFUSE),
        ("a foreign format field", _npz_with(lm, format=np.str_("hitogata-motion")), REFUSE),
        ("landmark names one short", _npz_with(lm, landmark_names=a["landmark_names"][:-1]), REFUSE),
    ]  # fmt: skip


def crafted_landmark_cases(s: _Suite) -> None:
    """Crafted landmark files to ``keyframes``; landmarks of another video."""
    for name, content, expect in crafted_landmarks(s.fx.read("landmarks")):
        s.add("keyframes", f"landmarks: {name}", s.argv("keyframes", landmarks=d("L.npz")), expect,
              files=(("L.npz", content),), quick=name == "NaN where the person was detected")  # fmt: skip
    s.add("keyframes", "landmarks of another video", s.argv("keyframes", video=str(SPORTS_VIDEO)),
          quick=True)  # fmt: skip
    s.add("estimate", "landmarks of another video", s.argv("estimate", landmarks=str(s.fx.landmarks)))
