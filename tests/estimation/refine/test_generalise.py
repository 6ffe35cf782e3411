"""Estimation on motion it was never tuned on: any heading, and a video that misleads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bodymodel.body import get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.poses import load_poses
from bodymodel.variants import mirror
from bodymodel.video import VideoReader
from estimation.evaluate import evaluate_qpos
from estimation.refine import EstimateSettings, estimate_motion
from estimation.synthetic.procedural import cartwheel, spin
from estimation.synthetic.synth import VIEWS, framing_camera, synthesise, synthetic_walk

FAST = dict(max_iter=2, max_samples=150)


def _heading_turn_deg(qpos: np.ndarray, axis: int) -> float:
    """Total unwrapped rotation (deg) of the root about a world axis (0 x, 2 z)."""
    r = Rotation.from_quat(qpos[:, 3:7], scalar_first=True)
    step = (r[1:] * r[:-1].inv()).as_rotvec()
    return float(np.degrees(step[:, axis].sum()))


@pytest.mark.parametrize(
    ("make", "view", "axis", "turn"),
    [(lambda: spin(2.0, duration_s=2.0), "three-quarter", 2, 720.0),
     (lambda: cartwheel(duration_s=2.0), "front", 0, 360.0)],
    ids=["spin_720", "cartwheel"],
)  # fmt: skip
def test_turns_through_any_heading_estimate(make, view: str, axis: int, turn: float,
                                            tmp_path: Path) -> None:  # fmt: skip
    """A 720-degree spin and a cartwheel (a full roll) estimate without refusal, and the
    estimate turns as the truth does (the spline used to refuse past 150 degrees)."""
    motion = make()
    cam = framing_camera(motion, 128, 96, *VIEWS[view])
    res = synthesise(motion, tmp_path, every=6, noise_deg=0.0, camera=cam)
    with VideoReader(res.video) as v:
        frames = v.read()
    poses = load_poses(res.keyframes)
    body = get_body()
    est = estimate_motion(body, Camera.load(res.camera), frames, poses.frames, poses.qpos,
                          motion.fps, EstimateSettings(**FAST))  # fmt: skip
    truth = np.asarray(motion.qpos)
    assert _heading_turn_deg(truth, axis) == pytest.approx(turn, abs=1.0)
    assert _heading_turn_deg(est.qpos, axis) == pytest.approx(turn, abs=3.0)
    m = evaluate_qpos(est.qpos, truth, poses.frames, res.visibility, body)
    s = evaluate_qpos(est.spline_qpos, truth, poses.frames, res.visibility, body)
    assert m.root_deg < 5.0 and s.root_deg < 5.0, (m.root_deg, s.root_deg)
    assert m.hinge_deg <= 1.0 * s.hinge_deg + 0.05, (m.hinge_deg, s.hinge_deg)


def test_a_misleading_video_leaves_the_spline(tmp_path: Path) -> None:
    """Keyframes of one walk, the frames of its mirror image behind them (every limb in
    the other phase): the image says the wrong thing everywhere, and the self-check
    keeps the result within 10 % of the spline's error."""
    truth_motion = synthetic_walk(41)
    cam = Camera.orbit(35, 10, 3.4, (0.6, 0, 0.9), 128, 96)
    video_dir, key_dir = tmp_path / "video", tmp_path / "keys"
    video_dir.mkdir()
    key_dir.mkdir()
    synthesise(mirror(truth_motion), video_dir, every=8, camera=cam)
    res = synthesise(truth_motion, key_dir, every=8, noise_deg=0.0, camera=cam)
    with VideoReader(video_dir / "video.mp4") as v:
        frames = v.read()
    poses = load_poses(res.keyframes)
    body = get_body()
    truth = np.asarray(truth_motion.qpos)
    out = {}
    for check in (False, True):
        est = estimate_motion(body, cam, frames, poses.frames, poses.qpos, 30.0,
                              EstimateSettings(self_check=check, **FAST))  # fmt: skip
        out[check] = evaluate_qpos(est.qpos, truth, poses.frames).hinge_deg
        spline = evaluate_qpos(est.spline_qpos, truth, poses.frames).hinge_deg
    # the image misleads: refined without the check, the result is worse than the spline
    assert out[False] > 1.1 * spline, (out, spline)
    assert out[True] <= 1.1 * spline, (out, spline)
    # and the self-check saw it: the refinement taken whole misses the held-out keyframes
    assert est.self_check is not None and est.self_check.whole_deg > est.self_check.spline_deg
