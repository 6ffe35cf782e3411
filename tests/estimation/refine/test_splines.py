"""Bezier/Hermite splines: key values, eq. 10 tangents, subdivision, locality, rotations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bodymodel.errors import InputError
from estimation.refine.splines import (
    BezierSpline,
    MotionSpline,
    de_casteljau,
    hermite_tangents,
    turn_keys,
)

KNOTS = np.array([0.0, 10.0, 25.0, 40.0])
VALUES = np.array([[0.0, 1.0], [2.0, -1.0], [1.0, 0.5], [3.0, 0.0]])


def test_hermite_passes_through_keys_exactly() -> None:
    s = BezierSpline.hermite(KNOTS, VALUES)
    assert np.array_equal(s.evaluate(KNOTS), VALUES)


def test_tangents_are_centred_differences_eq10() -> None:
    s = BezierSpline.hermite(KNOTS, VALUES)
    m = hermite_tangents(KNOTS, VALUES)
    assert np.allclose(m[1], (VALUES[2] - VALUES[0]) / (KNOTS[2] - KNOTS[0]))
    assert np.allclose(m[0], (VALUES[1] - VALUES[0]) / (KNOTS[1] - KNOTS[0]))
    # the curve's slope at every knot (from either side) is the tangent: C1 continuity
    h = 1e-6
    for i, t in enumerate(KNOTS):
        lo, hi = max(t - h, KNOTS[0]), min(t + h, KNOTS[-1])
        slope = (s.evaluate([hi]) - s.evaluate([lo])) / (hi - lo)
        assert np.allclose(slope[0], m[i], atol=1e-5)


def test_basis_is_a_partition_of_unity_and_local() -> None:
    s = BezierSpline.hermite(KNOTS, VALUES).subdivide_every(5)
    frames = np.arange(41)
    b = s.basis(frames)
    assert np.allclose(b.sum(1), 1.0)
    assert (b >= -1e-15).all()
    # an inner control point of segment i touches only the frames of segment i
    i = 3
    touched = frames[b[:, 3 * i + 1] != 0]
    assert touched.min() > s.knots[i] and touched.max() < s.knots[i + 1]


def test_de_casteljau_split_keeps_the_curve() -> None:
    s = BezierSpline.hermite(KNOTS, VALUES)
    fine = s.subdivide([3.0, 17.5, 30.0])
    t = np.linspace(0, 40, 401)
    assert np.allclose(fine.evaluate(t), s.evaluate(t), atol=1e-12)
    assert fine.n_segments == 6
    assert list(fine.key) == [True, False, True, False, True, False, True]
    left, right = de_casteljau(s.control[0:4], 0.5)
    assert np.allclose(left[3], right[0])


def test_free_rows_exclude_key_values() -> None:
    s = BezierSpline.hermite(KNOTS, VALUES).subdivide_every(5)
    free = s.free_rows
    assert not free[0::3][s.key].any()
    assert free[0::3][~s.key].all()
    assert free[1::3].all() and free[2::3].all()


def test_root_orientation_interpolates_on_rotations_without_euler_jumps() -> None:
    frames = np.array([0, 10, 20])
    q = np.zeros((3, 37))
    yaw = np.array([170.0, -178.0, -165.0])  # crosses +-180 degrees
    q[:, 3:7] = Rotation.from_euler("z", yaw[:, None], degrees=True).as_quat(scalar_first=True)
    ms = MotionSpline.from_keyframes(frames, q)
    out = ms.qpos(np.arange(21))
    assert np.allclose(np.abs(np.einsum("ij,ij->i", out[frames, 3:7], q[:, 3:7])), 1.0, atol=1e-12)
    r = Rotation.from_quat(out[:, 3:7], scalar_first=True)
    step = np.degrees((r[1:] * r[:-1].inv()).magnitude())
    assert step.max() < 3.0  # 35 degrees over 20 frames, never the long way round


@pytest.mark.parametrize("axis", [(0.0, 0.0, 1.0), (1.0, 0.0, 0.0)], ids=["spin", "cartwheel"])
def test_root_turns_through_720_degrees(axis: tuple[float, float, float]) -> None:
    # a spin about the vertical and a cartwheel-like roll about the forward axis, 720 deg
    # in 120 frames with a keyframe every 15 (90 deg apart): the spline follows the true
    # turn at every frame, whatever the heading, and the quaternions stay continuous
    frames = np.arange(0, 121, 15)
    n = np.asarray(axis)
    truth = Rotation.from_rotvec(np.outer(np.linspace(0, 4 * np.pi, 121), n))
    tilt = Rotation.from_euler("y", 0.2)  # off the principal axes
    rots = tilt * truth
    q = np.zeros((len(frames), 37))
    q[:, 3:7] = rots[frames].as_quat(scalar_first=True)
    ms = MotionSpline.from_keyframes(frames, q)
    out = ms.qpos(np.arange(121))
    err = np.degrees((Rotation.from_quat(out[:, 3:7], scalar_first=True) * rots.inv()).magnitude())
    assert err.max() < 0.5
    assert np.einsum("ij,ij->i", out[1:, 3:7], out[:-1, 3:7]).min() > 0.99
    values = ms.qpos_to_values(out, np.arange(121))
    assert np.abs(values[:, 3:6]).max() < 1e-9  # the correction is zero on the spline
    back = ms.values_to_qpos(values, np.arange(121))
    assert np.allclose(back, out, atol=1e-12)


@pytest.mark.parametrize("turns", [2.5, -2.5])
def test_steps_beyond_half_a_turn_go_the_way_the_body_turns(turns: float) -> None:
    # 2.5 turns in 90 frames, speeding up from rest and slowing down to it, a keyframe
    # every 15: the steps turn 67, 167, 217, 217, 167 and 67 degrees; the two middle
    # ones, alone, would be taken for 143 the other way; the neighbouring steps say which
    frames = np.arange(0, 91, 15)
    s = np.arange(91) / 90.0
    angle = 2.0 * np.pi * turns * (3.0 * s**2 - 2.0 * s**3)
    rots = Rotation.from_euler("y", 0.2) * Rotation.from_rotvec(np.outer(angle, [0.0, 0.0, 1.0]))
    q = np.zeros((len(frames), 37))
    q[:, 3:7] = rots[frames].as_quat(scalar_first=True)
    ms = MotionSpline.from_keyframes(frames, q)
    assert len(ms.base_frames) == len(frames) + 2  # a key in the middle of each long step
    out = ms.qpos(np.arange(91))
    err = np.degrees((Rotation.from_quat(out[:, 3:7], scalar_first=True) * rots.inv()).magnitude())
    assert err.max() < 12.0  # what interpolating 2.5 turns through 7 keys leaves
    t, qq = turn_keys(frames, q[:, 3:7])
    kept = np.isin(t, frames)
    assert np.allclose(np.abs(np.einsum("ij,ij->i", qq[kept], q[:, 3:7])), 1.0)  # keys kept
    # the short way throughout (as before) turns the body back between those keys
    short = MotionSpline(ms.spline, frames, q[:, 3:7]).qpos(np.arange(91))
    back = (Rotation.from_quat(short[:, 3:7], scalar_first=True) * rots.inv()).magnitude()
    assert np.degrees(back).max() > 90.0
    # small turns (a walk's pelvis) gain no key: the long way would be 350 degrees a step
    small = Rotation.from_euler("z", [[0.0], [8.0], [-5.0], [7.0], [0.0]], degrees=True)
    t, _ = turn_keys(np.arange(0, 61, 15), small.as_quat(scalar_first=True))
    assert np.array_equal(t, np.arange(0, 61, 15))


def test_needs_two_keyframes() -> None:
    with pytest.raises(InputError, match="two keyframes"):
        MotionSpline.from_keyframes(
            np.array([0]), np.zeros((1, 37)) + np.r_[0, 0, 0, 1, np.zeros(33)]
        )
