"""The body fitted to 2D landmarks made from a known pose (projected body points + noise)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bodymodel.body import get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.errors import InputError
from bodymodel.formats.retarget import import_motion
from estimation.body_points import BODY_POINTS, POINT_NAMES, BodyPoints, landmark_targets
from estimation.realvideo.keyframe_fit import fit_keyframes, fit_pose

DATA = Path(__file__).resolve().parents[2] / "data" / "motions"


@pytest.fixture(scope="module")
def scene() -> dict:
    motion = import_motion(DATA / "mixamo_walk.bvh").motion
    body = get_body(motion.body)
    centre = np.asarray(motion.qpos[30, :3])
    cam = Camera.look_at(
        centre + np.array([3.5, -2.0, 0.3]), centre, width=640, height=480, fovy_deg=50
    )
    return {"motion": motion, "body": body, "camera": cam}


def _landmarks(scene: dict, q: np.ndarray, px: float, m: float, seed: int = 0
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """MediaPipe-like arrays from the true body points: (33, 2), (33,), (33, 3), (13, 3)."""
    rng = np.random.default_rng(seed)
    cam = scene["camera"]
    p = BodyPoints(scene["body"])(q)
    uv, _ = cam.project(p)
    hips = p[[POINT_NAMES.index("hip_l"), POINT_NAMES.index("hip_r")]].mean(0)
    pc = (p - hips) @ cam.rotation
    lm, conf, world = np.full((33, 2), np.nan), np.zeros(33), np.full((33, 3), np.nan)
    for i, (idx, _, _) in enumerate(BODY_POINTS.values()):
        for j in idx:
            lm[j] = uv[i] + rng.normal(0, px, 2)
            conf[j] = 0.9
            world[j] = pc[i] + rng.normal(0, m, 3)
    return lm, conf, world, p


def test_targets_average_the_ears_and_take_the_least_confidence() -> None:
    lm = np.arange(33 * 2, dtype=float).reshape(33, 2)
    conf = np.linspace(0, 1, 33)
    t, c = landmark_targets(lm, conf)
    assert np.allclose(t[POINT_NAMES.index("head")], (lm[7] + lm[8]) / 2)
    assert c[POINT_NAMES.index("head")] == conf[7]
    assert np.allclose(t[POINT_NAMES.index("knee_r")], lm[26])
    lm[26] = np.nan
    assert landmark_targets(lm, conf)[1][POINT_NAMES.index("knee_r")] == 0.0


def test_fit_reprojects_and_finds_the_pose(scene: dict) -> None:
    frames = [10, 40]
    q_true = np.asarray(scene["motion"].qpos)[frames]
    data = [_landmarks(scene, q, px=2.0, m=0.03, seed=i) for i, q in enumerate(q_true)]
    res = fit_keyframes(scene["body"], scene["camera"], np.stack([d[0] for d in data]),
                        np.stack([d[1] for d in data]), np.stack([d[2] for d in data]))  # fmt: skip
    assert res.qpos.shape == (2, 37) and res.used.all()
    assert (res.reprojection_px < 4.0).all(), res.reprojection_px
    pts = BodyPoints(scene["body"])
    hip = [POINT_NAMES.index("hip_l"), POINT_NAMES.index("hip_r")]
    for q, (_, _, _, p_true) in zip(res.qpos, data):
        p = pts(q)
        rel = np.linalg.norm((p - p[hip].mean(0)) - (p_true - p_true[hip].mean(0)), axis=1)
        assert rel.mean() < 0.1, rel.mean()  # root-relative joint error below 10 cm
        assert np.linalg.norm(p[hip].mean(0) - p_true[hip].mean(0)) < 0.4  # depth from size


def test_the_3d_landmarks_settle_what_one_view_cannot(scene: dict) -> None:
    q = np.asarray(scene["motion"].qpos)[40]
    lm, conf, world, p_true = _landmarks(scene, q, px=2.0, m=0.03)
    pts = BodyPoints(scene["body"])
    with_3d = pts(fit_pose(scene["body"], scene["camera"], lm, conf, world)[0])
    without = pts(fit_pose(scene["body"], scene["camera"], lm, conf, None)[0])
    err3d = np.linalg.norm(with_3d - p_true, axis=1).mean()
    err2d = np.linalg.norm(without - p_true, axis=1).mean()
    assert err3d < 0.7 * err2d, (err3d, err2d)


def test_too_few_landmarks_is_an_input_error(scene: dict) -> None:
    q = np.asarray(scene["motion"].qpos)[0]
    lm, conf, _, _ = _landmarks(scene, q, px=0.0, m=0.0)
    conf[[23, 24]] = 0.1  # no hips
    with pytest.raises(InputError, match="too few confident landmarks"):
        fit_pose(scene["body"], scene["camera"], lm, conf)
    with pytest.raises(InputError, match="landmarks must be"):
        fit_keyframes(scene["body"], scene["camera"], lm, conf[None])
