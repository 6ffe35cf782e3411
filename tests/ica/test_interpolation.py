"""Storyboard interpolation: subspace, exact (= joint), learned."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.poses import PoseSet, poses_from_motion
from bodymodel.skeleton import HINGES, ROOT_POS, ROOT_QUAT
from ica.interpolation import curve_through, interpolate
from ica.model import MotionICA
from ica.priors import choose_beta, condition, fit_priors
from ica.signals import SignalSpec


@pytest.fixture(scope="module")
def halves(make_walk) -> tuple[MotionICA, Motion]:
    # 120 training frames keep the learned priors' fit (one 120-frame window) fast
    w = make_walk(360, seed=3)
    return MotionICA.fit(w.frames(0, 120)), w.frames(120)


def storyboard(motion: Motion, k: int) -> PoseSet:
    keys = np.arange(0, motion.n_frames, k)
    return poses_from_motion(motion.qpos, keys, motion.fps)


def held_error_deg(res_motion: Motion, truth: Motion, keys: np.ndarray) -> float:
    n = res_motion.n_frames
    held = ~np.isin(np.arange(n), keys)
    return float(np.degrees(np.abs(res_motion.hinges[held] - truth.hinges[:n][held])).mean())


@pytest.mark.parametrize("smooth", [False, True])
def test_exact_equals_joint_space_interpolation(halves, smooth: bool) -> None:
    ica, test = halves
    sb = storyboard(test, 10)
    exact = interpolate(sb, ica, mode="exact", smooth=smooth)
    joint = interpolate(sb, ica, mode="joint", smooth=smooth)
    assert np.abs(exact.motion.qpos - joint.motion.qpos).max() < 1e-10
    # and joint space is what scipy gives on the hinges directly
    f = sb.frames
    out = np.arange(f[-1] + 1)
    ref = (
        CubicSpline(f, sb.hinges, axis=0)(out)
        if smooth
        else np.column_stack([np.interp(out, f, c) for c in sb.hinges.T])
    )
    assert np.abs(joint.motion.hinges - ref).max() < 1e-12
    assert exact.keyframe_error.max() < 1e-10


def test_subspace_meets_keyframes_up_to_their_projection(halves) -> None:
    ica, test = halves
    sb = storyboard(test, 20)
    res = interpolate(sb, ica, mode="subspace")
    proj = ica.residual(sb.qpos[:, HINGES])
    np.testing.assert_allclose(res.keyframe_error, np.sqrt((proj**2).mean(1)), atol=1e-12)
    assert res.keyframe_error.min() > 1e-4  # the projection error is real
    # every frame lies in the subspace: no residual left
    assert np.abs(ica.residual(res.motion)).max() < 1e-10
    # the component curves are straight lines between the projected keyframes
    y_key = ica.transform(sb.qpos[:, HINGES])
    np.testing.assert_allclose(res.components[sb.frames], y_key, atol=1e-12)
    mid = (sb.frames[0] + sb.frames[1]) // 2
    u = (mid - sb.frames[0]) / (sb.frames[1] - sb.frames[0])
    np.testing.assert_allclose(res.components[mid], (1 - u) * y_key[0] + u * y_key[1], atol=1e-12)


def test_learned_meets_keyframes_and_beats_lines_on_a_smooth_walk(halves) -> None:
    ica, test = halves
    sb = storyboard(test, 5)
    res = interpolate(sb, ica, mode="learned")
    assert res.keyframe_error.max() < 1e-6
    lines = interpolate(sb, ica, mode="joint")
    e_l = held_error_deg(res.motion, test, sb.frames)
    e_j = held_error_deg(lines.motion, test, sb.frames)
    assert e_l < 0.8 * e_j, (e_l, e_j)


def test_learned_falls_back_to_lines_when_the_prior_knows_nothing() -> None:
    # random walks: a stationary prior has nothing to say between keyframes that the
    # straight line does not say better; whatever the cross-validation picks, the
    # result must not lose to straight lines on unseen data
    rng = np.random.default_rng(0)
    walk = np.cumsum(rng.normal(scale=0.05, size=(800, 2)), axis=0)
    train, test = walk[:400], walk[400:]
    ica = MotionICA.fit_signals(train, n_components=2)
    priors = fit_priors(ica)
    keys = np.arange(0, len(test), 20)
    t = np.arange(keys[-1] + 1) / 30.0
    held = ~np.isin(np.arange(keys[-1] + 1), keys)
    y_train, y_test = ica.transform(train), ica.transform(test)
    for i, p in enumerate(priors):
        beta = choose_beta([y_train[:, i]], 30.0, 20, p)
        est = condition(keys / 30.0, y_test[keys, i], t, p, beta)
        lines = np.interp(t, keys / 30.0, y_test[keys, i])
        truth = y_test[: keys[-1] + 1, i]
        e_gp = np.abs(est - truth)[held].mean()
        e_lines = np.abs(lines - truth)[held].mean()
        assert e_gp <= 1.05 * e_lines, (i, e_gp, e_lines)


def test_condition_limits() -> None:
    t_key = np.array([0.0, 0.5, 1.0, 1.5])
    y_key = np.array([0.0, 1.0, -1.0, 0.5])
    t = np.linspace(0, 1.5, 46)
    from ica.priors import ComponentPrior

    prior = ComponentPrior(1.0, 0.2, 0.0)
    for beta in (0.0, 1.0, np.inf):
        y = condition(t_key, y_key, t, prior, beta)
        np.testing.assert_allclose(y[::15], y_key, atol=1e-6)
    # a huge Wiener rate is the straight line
    np.testing.assert_allclose(
        condition(t_key, y_key, t, prior, 1e7), np.interp(t, t_key, y_key), atol=1e-4
    )


def test_root_path_and_holding(make_walk) -> None:
    w = make_walk(121, seed=4)
    sb = poses_from_motion(w.qpos, np.array([10, 60, 120]), 30)
    res = interpolate(sb, mode="joint")
    q = res.motion.qpos
    assert res.motion.n_frames == 121
    np.testing.assert_allclose(q[:10], np.broadcast_to(q[10], (10, q.shape[1])), atol=1e-12)
    np.testing.assert_allclose(
        q[35, ROOT_POS], 0.5 * (w.qpos[10, ROOT_POS] + w.qpos[60, ROOT_POS]), atol=1e-12
    )
    r = Rotation.from_quat(w.qpos[[10, 60], 3:7], scalar_first=True)
    half = r[0] * Rotation.from_rotvec((r[0].inv() * r[1]).as_rotvec() * 0.5)
    assert (Rotation.from_quat(q[35, ROOT_QUAT], scalar_first=True).inv() * half).magnitude() < 1e-9
    np.testing.assert_allclose(curve_through(np.array([0.0, 4.0]), np.array([[0.0], [2.0]]),
                                             np.array([2.0, 9.0]), False)[:, 0], [1.0, 2.0])  # fmt: skip


def test_interpolation_errors(halves) -> None:
    ica, test = halves
    sb = storyboard(test, 10)
    with pytest.raises(InputError, match="unknown interpolation mode"):
        interpolate(sb, ica, mode="spline")
    with pytest.raises(InputError, match="needs an ICA"):
        interpolate(sb, None, mode="subspace")
    rooted = MotionICA.fit(test, spec=SignalSpec(root_height=True))
    no_root = PoseSet(sb.frames, sb.qpos, np.zeros(len(sb), bool), sb.weights, sb.fps)
    with pytest.raises(InputError, match="root_position_m"):
        interpolate(no_root, rooted, mode="exact")


def test_retiming_to_another_rate(make_walk) -> None:
    w = make_walk(61, seed=6)
    sb = poses_from_motion(w.qpos, np.array([0, 30, 60]), 30)
    res = interpolate(sb, mode="joint", fps=60)
    assert res.motion.n_frames == 121 and res.motion.fps == 60
    np.testing.assert_allclose(res.motion.hinges[[0, 60, 120]], sb.hinges, atol=1e-12)
    np.testing.assert_allclose(
        res.motion.hinges[30], 0.5 * (sb.hinges[0] + sb.hinges[1]), atol=1e-12
    )
    with pytest.raises(InputError, match="one frame"):
        interpolate(poses_from_motion(w.qpos, np.array([0, 1]), 30), mode="joint", fps=10)


def test_root_signals_come_from_the_component_space(make_walk) -> None:
    w = make_walk(200, seed=8)
    ica = MotionICA.fit(w, spec=SignalSpec(root_height=True, root_orientation=True))
    sb = poses_from_motion(w.qpos, np.arange(0, 200, 10), 30)
    res = interpolate(sb, ica, mode="exact")
    q = res.motion.qpos
    # keyframes met exactly, root included (quaternion up to sign)
    np.testing.assert_allclose(q[sb.frames, ROOT_POS], sb.qpos[:, ROOT_POS], atol=1e-10)
    dots = np.abs(np.einsum("ij,ij->i", q[sb.frames, ROOT_QUAT], sb.qpos[:, ROOT_QUAT]))
    np.testing.assert_allclose(dots, 1.0, atol=1e-10)
    # between keyframes the height is the line of the keyframe heights (exact mode)
    np.testing.assert_allclose(q[5, 2], 0.5 * (w.qpos[0, 2] + w.qpos[10, 2]), atol=1e-10)
    sub = interpolate(sb, ica, mode="subspace")
    assert np.abs(ica.residual(sub.motion)).max() < 1e-10
