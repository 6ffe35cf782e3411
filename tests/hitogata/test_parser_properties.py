"""Property tests of every file reader: whatever the input, it parses to valid, finite values
or raises :class:`bodymodel.errors.InputError` (the one-line error of the command line),
never another exception.

Inputs are made by Hypothesis (derandomized, so runs repeat): documents built field by
field from odd values (NaN, infinities, 1e300, huge integers, strings, wrong lengths) and
seeded damage to valid files (the mutators of ``benchmarks/fuzz/mutations.py``).
"""

from __future__ import annotations

import io
import json
import math
import random
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from benchmarks.fuzz import (
    CAM01_VIDEO,
    MEDIAPIPE_REF,
    MOTIONS,
    POSE2SIM_TOML,
    YAML_CALIBRATION,
    mutate_bytes,
    mutate_json,
    mutate_npz,
    mutate_text,
)
from bodymodel.camera.calibration import read_calibration
from bodymodel.camera.pinhole import Camera
from bodymodel.errors import InputError
from bodymodel.formats.acclaim import acclaim_skeleton, parse_amc_text, parse_asf_text
from bodymodel.formats.bvh import parse_bvh_text, read_bvh
from bodymodel.formats.motion_files import load_motion_csv, load_motion_npz, save_motion
from bodymodel.formats.retarget import import_motion
from bodymodel.formats.source_skeleton import SourceSkeleton
from bodymodel.motion import Motion
from bodymodel.poses import PoseSet, load_poses, parse_poses, pose_file_height
from bodymodel.skeleton import HINGE_NAMES, NQ, ROOT_QUAT

SETTINGS = settings(max_examples=30, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])  # fmt: skip
FEW = settings(SETTINGS, max_examples=12)

WALK_BVH = (MOTIONS / "deepmimic_walk.bvh").read_text()
ASF = (MOTIONS / "cmu_playground.asf").read_text()
AMC = "".join(re.split(r"(?m)^(?=\d+\s*$)", (MOTIONS / "cmu_playground.amc").read_text())[:6])
CALIB_TOML = POSE2SIM_TOML.read_text()

# --- odd values --------------------------------------------------------------------------

ODD_FLOATS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, -1.0, 1e300, -1e300, 1e-300, 5e-324, 1e308]),
)
ODD_JSON_NUMBERS = st.one_of(ODD_FLOATS, st.integers(min_value=-(10**30), max_value=10**30))
ODD_JSON = st.one_of(ODD_JSON_NUMBERS, st.booleans(), st.none(), st.text(max_size=4),
                     st.lists(ODD_JSON_NUMBERS, max_size=4))  # fmt: skip
ODD_TEXT_NUMBERS = st.one_of(
    st.sampled_from(["nan", "NaN", "inf", "-inf", "1e300", "-1e300", "1e-300", "0", "-0", "-1",
                     "1e309", "9" * 40, "", "x", "1e", "0x1F", ".", "--1"]),
    ODD_FLOATS.map(repr),
    st.integers().map(str),
)  # fmt: skip


def maybe(valid: object, odd: st.SearchStrategy = ODD_JSON) -> st.SearchStrategy:
    """Mostly ``valid``, sometimes an odd value instead."""
    return st.one_of(st.just(valid), st.just(valid), odd)


def vector(n: int, valid: float = 0.5) -> st.SearchStrategy:
    """A list of about ``n`` numbers, some of them odd."""
    return st.one_of(st.lists(maybe(valid, ODD_JSON_NUMBERS), min_size=n, max_size=n),
                     st.lists(ODD_JSON_NUMBERS, max_size=n + 2), ODD_JSON)  # fmt: skip


# --- what valid means ---------------------------------------------------------------------


def finite(a: object) -> bool:
    return bool(np.isfinite(np.asarray(a, dtype=np.float64)).all())


def assert_skeleton(skel: SourceSkeleton) -> None:
    assert math.isfinite(skel.fps) and skel.fps > 0, skel.fps
    for name in ("offsets", "rest_pos", "rest_rot", "pos", "rot"):
        assert finite(getattr(skel, name)), name
    assert skel.pos.shape[0] >= 1 and skel.pos.shape[1] == len(skel.names)


def assert_motion(m: Motion) -> None:
    assert m.qpos.ndim == 2 and m.qpos.shape[1] == NQ and m.qpos.shape[0] >= 1
    assert finite(m.qpos)
    assert math.isfinite(m.fps) and m.fps > 0
    np.testing.assert_allclose(np.linalg.norm(m.qpos[:, ROOT_QUAT], axis=1), 1.0, atol=1e-6)
    b = m.body
    assert math.isfinite(b.height_m) and b.height_m > 0
    assert math.isfinite(b.mass_kg) and b.mass_kg > 0
    assert b.sex in ("male", "female")


def assert_poses(p: PoseSet) -> None:
    assert len(p) >= 1
    assert (np.diff(p.frames) > 0).all() and p.frames[0] >= 0
    assert finite(p.qpos) and finite(p.weights) and (p.weights > 0).all()
    assert p.fps is None or (math.isfinite(p.fps) and p.fps > 0), p.fps
    np.testing.assert_allclose(np.linalg.norm(p.qpos[:, ROOT_QUAT], axis=1), 1.0, atol=1e-6)


def assert_camera(c: Camera) -> None:
    assert isinstance(c.width, int) and isinstance(c.height, int)
    assert c.width > 0 and c.height > 0
    for v in (c.fx, c.fy):
        assert math.isfinite(v) and v > 0, v
    assert math.isfinite(c.cx) and math.isfinite(c.cy)
    assert finite(c.position) and finite(c.rotation)
    np.testing.assert_allclose(c.rotation @ c.rotation.T, np.eye(3), atol=1e-6)
    assert np.linalg.det(c.rotation) == pytest.approx(1.0, abs=1e-6)
    assert len(c.distortion) in (0, 4, 5, 8, 12, 14) and finite(list(c.distortion) or [0.0])


def parses_or_refuses(parse: Callable[[], object], check: Callable[[Any], None]) -> None:
    """``check(parse())`` unless ``parse`` raises InputError; any other exception fails."""
    try:
        value = parse()
    except InputError as exc:
        assert str(exc).strip(), "an InputError needs a message"
        assert "\n" not in str(exc).strip(), f"a multi-line message: {exc}"
        return
    check(value)


# --- BVH ------------------------------------------------------------------------------------

CHANNELS = ["Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation", "Wrotation"]


@st.composite
def bvh_documents(draw: st.DrawFn) -> str:
    """A small BVH: a chain of joints with odd offsets, channels, counts and values."""
    n = draw(st.integers(1, 4))
    joints = []
    n_channels = 0
    for i in range(n):
        offset = " ".join(draw(st.lists(ODD_TEXT_NUMBERS, min_size=3, max_size=3)))
        chans = draw(st.lists(st.sampled_from(CHANNELS), min_size=0, max_size=6))
        declared = draw(st.one_of(st.just(len(chans)), st.integers(-1, 8)))
        n_channels += len(chans)
        kind = "ROOT" if i == 0 else "JOINT"
        joints.append(f"{kind} j{i}\n{{\nOFFSET {offset}\nCHANNELS {declared} {' '.join(chans)}\n")
    frames = draw(st.integers(0, 3))
    declared_frames = draw(st.one_of(st.just(str(frames)), ODD_TEXT_NUMBERS))
    frame_time = draw(st.one_of(st.just("0.0333"), ODD_TEXT_NUMBERS))
    rows = [" ".join(draw(st.lists(st.one_of(st.just("1.5"), ODD_TEXT_NUMBERS),
                                   min_size=n_channels, max_size=n_channels)))
            for _ in range(frames)]  # fmt: skip
    end = "End Site\n{\nOFFSET 0 1 0\n}\n" if draw(st.booleans()) else ""
    return ("HIERARCHY\n" + "".join(joints) + end + "}\n" * n + "MOTION\n"
            f"Frames: {declared_frames}\nFrame Time: {frame_time}\n" + "\n".join(rows) + "\n")  # fmt: skip


@SETTINGS
@given(text=bvh_documents())
@example(text="HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\n"
              "Frame Time: 1e-300\n5\n")
@example(text="HIERARCHY\nROOT j0\n{\nOFFSET nan 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 1\n"
              "Frame Time: 0.03\n1e300\n")
def test_bvh_documents_parse_or_refuse(text: str) -> None:
    parses_or_refuses(lambda: parse_bvh_text(text), assert_skeleton)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1))
def test_damaged_bvh_files_parse_or_refuse(seed: int) -> None:
    damaged = mutate_text(WALK_BVH.encode(), random.Random(seed))
    parses_or_refuses(lambda: parse_bvh_text(damaged.decode("utf-8", errors="replace")), assert_skeleton)


@FEW
@given(seed=st.integers(0, 2**32 - 1))
def test_damaged_bvh_files_import_or_refuse(seed: int, workdir: Path) -> None:
    """The whole import (read, retarget onto the body) of a damaged clip."""
    path = workdir / "damaged.bvh"
    path.write_bytes(mutate_text(WALK_BVH.encode(), random.Random(seed)))
    parses_or_refuses(lambda: import_motion(path).motion, assert_motion)


@FEW
@given(data=st.binary(max_size=300))
def test_any_bytes_named_bvh_parse_or_refuse(data: bytes, workdir: Path) -> None:
    path = workdir / "any.bvh"
    path.write_bytes(b"HIERARCHY\n" + data if data[:1] == b"R" else data)
    parses_or_refuses(lambda: read_bvh(path), assert_skeleton)


# --- ASF/AMC --------------------------------------------------------------------------------


def _acclaim(asf_text: str, amc_text: str) -> SourceSkeleton:
    asf = parse_asf_text(asf_text)
    return acclaim_skeleton(asf, parse_amc_text(amc_text, asf), 120.0)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), damage_asf=st.booleans())
def test_damaged_acclaim_files_parse_or_refuse(seed: int, damage_asf: bool) -> None:
    rng = random.Random(seed)
    asf, amc = ASF, AMC
    if damage_asf:
        asf = mutate_text(ASF.encode(), rng).decode("utf-8", errors="replace")
    else:
        amc = mutate_text(AMC.encode(), rng).decode("utf-8", errors="replace")
    parses_or_refuses(lambda: _acclaim(asf, amc), assert_skeleton)


@SETTINGS
@given(edits=st.lists(st.tuples(st.integers(0, 10**6), ODD_TEXT_NUMBERS), min_size=1, max_size=4))
def test_amc_values_replaced_by_odd_numbers_parse_or_refuse(edits: list[tuple[int, str]]) -> None:
    numbers = list(re.finditer(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", AMC.split(":DEGREES", 1)[1]))
    base = AMC.index(":DEGREES") + len(":DEGREES")
    text = AMC
    for k, value in sorted(((k % len(numbers), v) for k, v in edits), key=lambda e: -e[0]):
        m = numbers[k]
        text = text[: base + m.start()] + value + text[base + m.end() :]
    parses_or_refuses(lambda: _acclaim(ASF, text), assert_skeleton)


# --- pose files: keyframes and storyboards ---------------------------------------------------

HINGE_KEYS = st.one_of(st.sampled_from(HINGE_NAMES[:6]), st.text(max_size=6))
POSE = st.fixed_dictionaries(
    {"frame": maybe(0, st.one_of(ODD_JSON, st.integers(-(10**30), 10**30)))},
    optional={
        "root_position_m": vector(3),
        "root_orientation_deg": vector(3, 10.0),
        "root_quat_wxyz": vector(4, 0.5),
        "joints_deg": st.one_of(st.dictionaries(HINGE_KEYS, ODD_JSON_NUMBERS, max_size=3), ODD_JSON),
        "weight": ODD_JSON,
        "comment": st.text(max_size=5),
        "speed": ODD_JSON,
    },
)
POSE_DOCS = st.one_of(
    st.fixed_dictionaries(
        {"poses": st.one_of(st.lists(POSE, max_size=4), ODD_JSON)},
        optional={"format": st.sampled_from(["hitogata-poses", "hitogata-camera", ""]),
                  "fps": ODD_JSON, "height_m": ODD_JSON},
    ),
    ODD_JSON,
)  # fmt: skip


def _frames_increasing(doc: object) -> object:
    """Most drawn poses get increasing frames, so the checks past the frames run too."""
    if isinstance(doc, dict) and isinstance(doc.get("poses"), list):
        for k, pose in enumerate(doc["poses"]):
            if isinstance(pose, dict) and pose.get("frame") == 0:
                pose["frame"] = 5 * k
    return doc


@SETTINGS
@given(doc=POSE_DOCS.map(_frames_increasing))
@example(doc={"poses": [{"frame": 0, "root_quat_wxyz": [1e300, 1e300, 0.0, 0.0]}]})
@example(doc={"fps": 0, "poses": [{"frame": 0}]})
@example(doc={"poses": [{"frame": 10**30}]})
@example(doc={"poses": [{"frame": 0, "joints_deg": {"hip_l_y": 1e300}}]})
def test_pose_documents_parse_or_refuse(doc: object) -> None:
    parses_or_refuses(lambda: parse_poses(doc), assert_poses)


def _height_ok(h: float | None) -> None:
    assert h is None or 0.5 <= h <= 2.5, h


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1))
def test_damaged_pose_files_load_or_refuse(seed: int, workdir: Path, valid_files: dict) -> None:
    path = workdir / "damaged_poses.json"
    path.write_bytes(mutate_json(valid_files["poses"], random.Random(seed)))
    parses_or_refuses(lambda: load_poses(path), assert_poses)
    parses_or_refuses(lambda: pose_file_height(path), _height_ok)


# --- cameras -------------------------------------------------------------------------------

CAMERA_BASE = {"format": "hitogata-camera", "width": 64, "height": 48, "fx": 58.0, "fy": 58.0,
               "cx": 31.5, "cy": 23.5, "position": [4.0, 2.0, 1.5]}  # fmt: skip
CAMERA_DOCS = st.fixed_dictionaries(
    {k: maybe(v) for k, v in CAMERA_BASE.items() if k != "format"},
    optional={
        "format": maybe("hitogata-camera"),
        "look_at": vector(3, 0.9),
        "up": vector(3, 1.0),
        "rotation": st.one_of(st.just([[0, 0, 1], [-1, 0, 0], [0, -1, 0]]),
                              st.lists(vector(3), max_size=4), ODD_JSON),
        "fovy_deg": maybe(50.0),
        "distortion": st.one_of(vector(4, 0.01), vector(5, 0.0), ODD_JSON),
    },
)  # fmt: skip


@SETTINGS
@given(doc=CAMERA_DOCS)
@example(doc={**CAMERA_BASE, "distortion": [1e30, 0.0, 0.0, 0.0]})
@example(doc={**CAMERA_BASE, "look_at": [4.0, 2.0, 1.5]})
def test_camera_documents_parse_or_refuse(doc: dict) -> None:
    if "look_at" not in doc and "rotation" not in doc:
        doc["look_at"] = [0.0, 0.0, 0.9]
    parses_or_refuses(lambda: Camera.from_json(doc), assert_camera)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1))
def test_damaged_camera_files_load_or_refuse(seed: int, workdir: Path, valid_files: dict) -> None:
    path = workdir / "damaged_camera.json"
    path.write_bytes(mutate_json(valid_files["camera"], random.Random(seed)))
    parses_or_refuses(lambda: Camera.load(path), assert_camera)


# --- calibrations ----------------------------------------------------------------------------


def _toml_list(values: list[str]) -> str:
    return "[ " + ", ".join(values) + "]"


@st.composite
def toml_calibrations(draw: st.DrawFn) -> str:
    """A one-camera Pose2Sim calibration whose numbers may be odd (TOML's own nan and inf,
    1e300, integers past 64 bits, wrong counts)."""

    def numbers(valid: list[str]) -> str:
        if draw(st.integers(0, 3)):
            return _toml_list([draw(st.one_of(st.just(v), st.just(v), TOML_NUMBERS)) for v in valid])
        return _toml_list(draw(st.lists(TOML_NUMBERS, max_size=5)))

    matrix = "[ " + ", ".join(numbers(row) for row in
                              (["1500.0", "0.0", "540.0"], ["0.0", "1500.0", "960.0"], ["0.0", "0.0", "1.0"])) + "]"  # fmt: skip
    return ("[cam01]\nname = \"cam01\"\n"
            f"size = {numbers(['1080.0', '1920.0'])}\nmatrix = {matrix}\n"
            f"distortions = {numbers(['-0.04', '0.13', '0.0006', '0.0007'])}\n"
            f"rotation = {numbers(['1.68', '1.04', '-0.41'])}\n"
            f"translation = {numbers(['0.32', '0.95', '2.89'])}\n"
            f"fisheye = {draw(st.sampled_from(['false', 'false', 'true', '0']))}\n")  # fmt: skip


TOML_NUMBERS = st.one_of(
    st.sampled_from(["nan", "inf", "-inf", "1e300", "-1e300", "1e-300", "0.0", "-1.0", "0",
                     str(2**70), "1e309", '"x"', "[]", "true"]),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
)  # fmt: skip


@SETTINGS
@given(text=toml_calibrations())
def test_toml_calibrations_read_or_refuse(text: str, workdir: Path) -> None:
    path = workdir / "drawn.toml"
    path.write_text(text)
    parses_or_refuses(lambda: read_calibration(path), _assert_calibration)


def _assert_calibration(cams: list) -> None:
    assert cams
    for cam in cams:
        assert_camera(cam.camera)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), yaml=st.booleans())
def test_damaged_calibration_files_read_or_refuse(seed: int, yaml: bool, workdir: Path) -> None:
    text = YAML_CALIBRATION if yaml else CALIB_TOML
    path = workdir / ("damaged.yml" if yaml else "damaged.toml")
    path.write_bytes(mutate_text(text.encode(), random.Random(seed)))
    parses_or_refuses(lambda: read_calibration(path), _assert_calibration)


# --- npz motions, ICA and landmark files -------------------------------------------------------

QPOS = st.one_of(
    st.integers(0, 3).flatmap(lambda t: st.lists(st.lists(ODD_FLOATS, min_size=NQ, max_size=NQ),
                                                 min_size=t, max_size=t)).map(lambda rows: np.array(rows, dtype=np.float64).reshape(-1, NQ)),
    st.sampled_from(["standing", "strings", "wide", "flat"]),
)  # fmt: skip


def _qpos(spec: object) -> np.ndarray:
    if isinstance(spec, np.ndarray):
        q = spec.copy()
        if len(q):
            q[:, ROOT_QUAT] = [1.0, 0.0, 0.0, 0.0]
        return q
    standing = np.zeros((3, NQ))
    standing[:, 3] = 1.0
    standing[:, 2] = 0.9
    return {"standing": standing, "strings": standing.astype(str), "wide": np.zeros((3, NQ + 1)),
            "flat": np.zeros(NQ)}[spec]  # type: ignore[index]


NPZ_SCALARS = st.one_of(ODD_FLOATS, st.integers(-(2**63), 2**63 - 1), st.text(max_size=3),
                        st.lists(ODD_FLOATS, max_size=3))  # fmt: skip


@SETTINGS
@given(qpos=QPOS, fps=st.one_of(st.just(30.0), NPZ_SCALARS),
       extra=st.dictionaries(st.sampled_from(["height_m", "mass_kg", "sex", "format", "joint_names"]),
                       NPZ_SCALARS, max_size=3))  # fmt: skip
@example(qpos="standing", fps=30.0, extra={"joint_names": 0.0})
@example(qpos="standing", fps=1e300, extra={})
@example(qpos="strings", fps=30.0, extra={})
def test_npz_motions_load_or_refuse(qpos: object, fps: object, extra: dict, workdir: Path) -> None:
    path = workdir / "drawn.npz"
    buf = io.BytesIO()
    np.savez(buf, qpos=_qpos(qpos), fps=np.asarray(fps), **{k: np.asarray(v) for k, v in extra.items()})
    path.write_bytes(buf.getvalue())
    parses_or_refuses(lambda: load_motion_npz(path), assert_motion)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), kind=st.sampled_from(["motion", "ica", "landmarks"]))
def test_damaged_npz_files_load_or_refuse(seed: int, kind: str, workdir: Path, valid_files: dict) -> None:
    from estimation.realvideo.landmarks import load_landmarks
    from ica.model import MotionICA

    path = workdir / f"damaged_{kind}.npz"
    data = valid_files[kind]
    rng = random.Random(seed)
    path.write_bytes(mutate_npz(data, rng) if rng.random() < 0.8 else mutate_bytes(data, rng))
    load, check = {
        "motion": (load_motion_npz, assert_motion),
        "ica": (MotionICA.load, _assert_ica),
        "landmarks": (load_landmarks, _assert_landmarks),
    }[kind]
    parses_or_refuses(lambda: load(path), check)


def _assert_ica(ica: object) -> None:
    for name in ("mean", "basis", "unmixing", "eigenvalues", "variance_explained"):
        assert finite(getattr(ica, name)), name
    assert ica.basis.shape == (ica.n_signals, ica.basis.shape[1])  # type: ignore[attr-defined]


def _assert_landmarks(lm: object) -> None:
    detected = lm.detected  # type: ignore[attr-defined]
    assert finite(lm.landmarks[detected]) and finite(lm.world[detected])  # type: ignore[attr-defined]
    assert math.isfinite(lm.fps) and lm.fps > 0  # type: ignore[attr-defined]


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1))
def test_damaged_motion_csv_files_load_or_refuse(seed: int, workdir: Path, valid_files: dict) -> None:
    path = workdir / "damaged.csv"
    path.write_bytes(mutate_text(valid_files["csv"], random.Random(seed)))
    parses_or_refuses(lambda: load_motion_csv(path), assert_motion)


# --- fixtures --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One folder for every example's file (each example overwrites it)."""
    return tmp_path_factory.mktemp("parser-properties")


@pytest.fixture(scope="module")
def valid_files(workdir: Path) -> Examples:
    """Valid examples to damage: a motion (.npz, .csv), its ICA, cam01's landmarks, a
    keyframe file and a camera."""
    from estimation.realvideo.landmarks import Landmarks, VideoSignature, mask_size, save_landmarks
    from ica.model import MotionICA

    motion = import_motion(MOTIONS / "deepmimic_walk.bvh").motion
    save_motion(workdir / "walk.npz", motion)
    save_motion(workdir / "walk.csv", motion)
    MotionICA.fit([motion]).save(workdir / "ica.npz")
    ref = np.load(MEDIAPIPE_REF)
    n = 6  # the first frames of cam01, as if the video were that long
    w, h = (int(v) for v in ref["image_size"])
    mw, mh = mask_size((w, h))
    full = VideoSignature.of(CAM01_VIDEO)
    save_landmarks(workdir / "lm.npz", Landmarks(
        landmarks=ref["landmarks"][:n], z=ref["z"][:n], confidence=ref["visibility"][:n],
        presence=np.ones((n, 33)), world=ref["world"][:n], detected=ref["detected"][:n].astype(bool),
        mask=np.zeros((n, mh, mw), np.uint8), fps=30.0, image_size=(w, h),
        video=VideoSignature(full.size_bytes, n, w, h, full.head_sha256), model="reference",
        model_sha256="0" * 64, person="largest"))  # fmt: skip
    poses = {"format": "hitogata-poses", "fps": 30, "height_m": 1.7, "poses": [
        {"frame": 0, "root_position_m": [0, 0, 0.9], "root_orientation_deg": [10, 0, 0],
         "joints_deg": {"hip_l_y": -20, "knee_l_y": 30}},
        {"frame": 12, "root_position_m": [0.5, 0, 0.9], "root_quat_wxyz": [1, 0, 0, 0.1],
         "joints_deg": {"hip_l_y": 10}, "weight": 0.5, "comment": "by hand"}]}  # fmt: skip
    camera = Camera.look_at((3.0, -1.0, 1.2), (0.0, 0.0, 0.9), width=64, height=48, fovy_deg=50)
    camera.save(workdir / "camera.json")
    return Examples(motion=(workdir / "walk.npz").read_bytes(), csv=(workdir / "walk.csv").read_bytes(),
                    ica=(workdir / "ica.npz").read_bytes(), landmarks=(workdir / "lm.npz").read_bytes(),
                    poses=json.dumps(poses).encode(), camera=(workdir / "camera.json").read_bytes())  # fmt: skip


class Examples(dict):
    """The valid examples by kind (bytes), short in Hypothesis's reports."""

    def __repr__(self) -> str:
        return f"<valid examples: {', '.join(self)}>"


def test_the_valid_examples_are_valid(valid_files: dict, workdir: Path) -> None:
    """The property tests start from files that parse and pass the checks."""
    from ica.model import MotionICA

    assert_motion(load_motion_npz(workdir / "walk.npz"))
    assert_motion(load_motion_csv(workdir / "walk.csv"))
    assert MotionICA.load(workdir / "ica.npz").n_signals == 30
    (workdir / "poses.json").write_bytes(valid_files["poses"])
    assert_poses(load_poses(workdir / "poses.json"))
    assert_camera(Camera.load(workdir / "camera.json"))
    assert_skeleton(parse_bvh_text(WALK_BVH))
    assert_skeleton(_acclaim(ASF, AMC))
    for cam in read_calibration(POSE2SIM_TOML):
        assert_camera(cam.camera)
    (workdir / "cam.yml").write_text(YAML_CALIBRATION)
    (cam,) = read_calibration(workdir / "cam.yml")
    assert (cam.camera.width, cam.camera.height) == (1920, 1080)
