"""The landmark term: its geometry, its saturation, and an estimate it improves."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from bodymodel.body import get_body
from bodymodel.kinematics import link_poses
from bodymodel.skeleton import LINK_NAMES
from estimation.body_points import BODY_POINTS, BodyPoints
from estimation.evaluate import evaluate_qpos
from estimation.refine import EstimateSettings, estimate_motion
from estimation.refine.terms.landmark import (
    LINK_POINTS,
    LandmarkTargets,
    direction_errors,
    link_bones,
    link_point_indices,
    points_in_link_frame,
    saturated_errors,
)
from estimation.synthetic.synth import synthetic_landmarks, synthetic_world_landmarks


@pytest.fixture(scope="module")
def walk(tiny_walk: Callable[[float], dict]) -> dict:
    data = tiny_walk(4.0)
    lm, conf = synthetic_landmarks(data["camera"], get_body(), data["truth"])
    world = synthetic_world_landmarks(data["camera"], get_body(), data["truth"])
    return {**data, "landmarks": lm, "confidence": conf, "world": world}


def test_points_ride_on_their_links(walk: dict) -> None:
    body = get_body()
    q = walk["truth"][:5]
    pos, rot = link_poses(body, q)
    world = np.stack([BodyPoints(body)(x) for x in q])
    for link in range(len(LINK_NAMES)):
        local = points_in_link_frame(body, pos, rot, link)
        back = np.einsum("fij,fnj->fni", rot[:, link], local) + pos[:, link, None]
        assert np.allclose(back, world[:, link_point_indices(link)], atol=1e-12)
    assert sorted({p for ps in LINK_POINTS.values() for p in ps}) == sorted(BODY_POINTS)


def test_errors_saturate(walk: dict) -> None:
    cam = walk["camera"]
    world = np.array([[[0.3, 0.0, 0.9]]])
    uv, _ = cam.project(world)
    for off, expect in ((0.5, 0.5 / np.sqrt(1 + (0.5 / 3) ** 2)), (30.0, 30 / np.sqrt(101))):
        t = LandmarkTargets(np.full((1, 13, 2), np.nan), np.zeros((1, 13)), 1.0)
        t.pixels[0, 0] = uv[0, 0] - [off, 0.0]
        e = saturated_errors(cam, world, t, np.array([0]), cap=3.0)
        assert e[0, 0] == pytest.approx(expect) and e[0, 1] == pytest.approx(0.0, abs=1e-9)
    # a missing landmark says nothing
    t = LandmarkTargets(np.full((1, 13, 2), np.nan), np.zeros((1, 13)), 1.0)
    assert np.all(saturated_errors(cam, world, t, np.array([0]), 3.0) == 0)


def test_landmarks_improve_the_estimate(walk: dict) -> None:
    p = walk["poses"]
    lt = LandmarkTargets.from_landmarks(walk["landmarks"], walk["confidence"], 0.02)
    out = {}
    for name, targets in (("without", None), ("with", lt)):
        s = EstimateSettings(max_iter=3, max_samples=120, self_check=False, landmark_weight=1.0)
        res = estimate_motion(get_body(), walk["camera"], walk["frames"], p.frames, p.qpos,
                              30.0, s, landmarks=targets)  # fmt: skip
        out[name] = evaluate_qpos(res.qpos, walk["truth"], p.frames)
        assert np.array_equal(res.qpos[p.frames, 7:], p.qpos[:, 7:])  # keys stay exact
        if targets is not None:
            assert all(r.cost_after <= r.cost_before for r in res.links)
            assert all("landmarks" in r.terms_after for r in res.links)
        # the cover term is on without landmarks and off with them (landmark_cover 0)
        covered = {r.link for r in res.links if "cover" in r.terms_after}
        assert (covered == set()) if targets is not None else covered, covered
    spline = evaluate_qpos(res.spline_qpos, walk["truth"], p.frames)
    assert out["with"].mpjpe_mm < 0.75 * min(out["without"].mpjpe_mm, spline.mpjpe_mm), (
        out,
        spline,
    )


def test_bone_directions_vanish_at_the_truth(walk: dict) -> None:
    """At the true poses every bone points where the exact 3D landmarks say; turning a
    limb by 10 degrees costs about 10 degrees' worth (0.17 in unit-vector difference)."""
    body = get_body()
    q = walk["truth"].copy()
    lt = LandmarkTargets.from_landmarks(walk["landmarks"], walk["confidence"], 0.02,
                                        world=walk["world"])  # fmt: skip
    pos, rot = link_poses(body, q)
    for link in range(len(LINK_NAMES)):
        bones, points, ends = link_bones(link)
        if not len(bones):
            continue
        local = points_in_link_frame(body, pos, rot, link, points)
        world = np.einsum("fij,fnj->fni", rot[:, link], local) + pos[:, link, None]
        e = direction_errors(walk["camera"].rotation, world, lt, bones, ends, 1.0, 1e6)
        assert np.abs(e).max() < 1e-9, LINK_NAMES[link]
    # the left upper arm turned 10 degrees about its shoulder's first axis
    link = LINK_NAMES.index("upper_arm_l")
    bones, points, ends = link_bones(link)
    q2 = q.copy()
    q2[:, 7 + 3 * (link - 1)] += np.radians(10.0)
    pos2, rot2 = link_poses(body, q2)
    local = points_in_link_frame(body, pos2, rot2, link, points)
    world = np.einsum("fij,fnj->fni", rot2[:, link], local) + pos2[:, link, None]
    e = direction_errors(walk["camera"].rotation, world, lt, bones, ends, 1.0, 1e6)
    assert np.linalg.norm(e, axis=1).max() == pytest.approx(2 * np.sin(np.radians(5.0)), rel=1e-6)


def test_bone_directions_tell_depth(walk: dict) -> None:
    """With the 3D landmarks' directions the estimate's joints come nearer the truth
    than with the 2D landmarks alone (one camera does not see depth)."""
    p = walk["poses"]
    out = {}
    for w_dir in (0.0, 1.0):
        lt = LandmarkTargets.from_landmarks(walk["landmarks"], walk["confidence"], 0.02,
                                            world=walk["world"])  # fmt: skip
        s = EstimateSettings(max_iter=3, max_samples=120, self_check=False, landmark_weight=1.0,
                             landmark_direction_weight=w_dir)  # fmt: skip
        res = estimate_motion(get_body(), walk["camera"], walk["frames"], p.frames, p.qpos,
                              30.0, s, landmarks=lt)  # fmt: skip
        out[w_dir] = evaluate_qpos(res.qpos, walk["truth"], p.frames)
        assert all(r.cost_after <= r.cost_before for r in res.links)
        assert ("directions" in res.links[-1].terms_after) == (w_dir > 0)
    assert out[1.0].mpjpe_mm < 0.95 * out[0.0].mpjpe_mm, out


def test_fitted_keyframes_move_towards_the_landmarks(walk: dict) -> None:
    """Keyframes 4 degrees off, given weight 0.5 (as ``hitogata keyframes`` writes fitted
    poses), are freed: with exact landmarks their hinge error at the keyframes falls;
    with weight 1 they stay exactly as given."""
    p = walk["poses"]
    lt = LandmarkTargets.from_landmarks(walk["landmarks"], walk["confidence"], 0.02,
                                        world=walk["world"])  # fmt: skip
    s = EstimateSettings(max_iter=3, max_samples=120, self_check=False, landmark_weight=3.0)
    out = {}
    for w in (1.0, 0.5):
        res = estimate_motion(get_body(), walk["camera"], walk["frames"], p.frames, p.qpos,
                              30.0, s, landmarks=lt, key_weights=np.full(len(p.frames), w))  # fmt: skip
        out[w] = np.degrees(np.abs(res.qpos[p.frames, 7:] - walk["truth"][p.frames, 7:])).mean()
        if w == 1.0:
            assert np.array_equal(res.qpos[p.frames, 7:], p.qpos[:, 7:])
    start = np.degrees(np.abs(p.qpos[:, 7:] - walk["truth"][p.frames, 7:])).mean()
    assert out[1.0] == pytest.approx(start)
    assert out[0.5] < 0.9 * start, (out, start)
