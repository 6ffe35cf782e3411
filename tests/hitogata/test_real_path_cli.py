"""The real path end to end on a real clip: landmarks, camera, keyframes, estimate with
landmarks, and the estimate's one-line errors about landmark files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bodymodel.body import get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.formats.motion_files import load_motion
from bodymodel.poses import pose_file_height
from estimation.body_points import POINT_NAMES, BodyPoints
from estimation.realvideo import load_landmarks
from hitogata.cli import main

TESTS = Path(__file__).resolve().parents[1]
VIDEO = TESTS / "data" / "video" / "pose2sim_cam01_540x960.mp4"
SPORTS = TESTS / "data" / "video" / "sports2d_demo_884x498.mp4"
CALIB = TESTS / "data" / "calibration" / "pose2sim_Calib.toml"
FAST = ["--no-self-check", "--iterations", "3", "--scale", "0.25", "--quiet"]


@pytest.fixture(scope="module")
def real(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("real")
    mp = pytest.MonkeyPatch()
    mp.setenv("XDG_CACHE_HOME", str(d / "cache"))
    files = {"lm": d / "L.npz", "cam": d / "cam.json", "keys": d / "keys.json", "dir": d}
    assert main(["landmarks", str(VIDEO), "--out", str(files["lm"])]) == 0
    assert main(["landmarks", str(SPORTS), "--out", str(d / "other.npz")]) == 0
    mp.undo()
    assert main(["camera", "--from", str(CALIB), "--name", "cam01", "--scale", "0.5", "--out",
                 str(files["cam"])]) == 0  # fmt: skip
    assert main(["keyframes", str(VIDEO), "--landmarks", str(files["lm"]), "--camera",
                 str(files["cam"]), "--auto", "4", "--height", "floor", "--out",
                 str(files["keys"])]) == 0  # fmt: skip
    return files


def test_estimate_follows_the_landmarks(real: dict, capsys: pytest.CaptureFixture) -> None:
    out = real["dir"] / "est.npz"
    assert main(["estimate", str(VIDEO), "--keyframes", str(real["keys"]), "--camera",
                 str(real["cam"]), "--landmarks", str(real["lm"]), "--out", str(out), *FAST]) == 0  # fmt: skip
    capsys.readouterr()
    motion = load_motion(out)
    # the stature the keyframes found on the floor is the body the motion is for
    assert motion.body.height_m == pytest.approx(pose_file_height(real["keys"]))
    assert 1.5 < motion.body.height_m < 1.75
    lm = load_landmarks(real["lm"])
    cam = Camera.load(real["cam"])
    pts = BodyPoints(get_body(motion.body))
    joints = [POINT_NAMES.index(n) for n in ("elbow_l", "elbow_r", "knee_l", "knee_r")]
    mp_idx = [13, 14, 25, 26]
    uv = np.stack([cam.project(pts(q)[joints])[0] for q in np.asarray(motion.qpos)])
    err = np.linalg.norm(uv - lm.landmarks[:, mp_idx], axis=-1)
    # the body's elbows and knees land on the person's within a few percent of their height
    assert np.median(err) < 6.0, np.median(err)  # 3.1 px measured; the person is 700 px tall


def test_estimate_refuses_landmarks_of_another_video(real: dict, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture) -> None:  # fmt: skip
    out = tmp_path / "est.npz"
    assert main(["estimate", str(VIDEO), "--keyframes", str(real["keys"]), "--camera",
                 str(real["cam"]), "--landmarks", str(real["dir"] / "other.npz"), "--out",
                 str(out), *FAST]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "these landmarks were made from another video" in err
    assert len(err.strip().splitlines()) == 1 and not out.exists()
