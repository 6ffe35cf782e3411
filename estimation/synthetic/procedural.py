"""Procedural test motions of kinds that no mocap clip in the repository contains.

The clips under ``tests/data/motions`` are walks, runs and playground moves; an
estimator tuned on them has never seen a pirouette, a cartwheel, a punch, a kick or a
jump. Each function here builds one such motion for a body from a few key poses, at any
frame rate, for checking estimation on unseen motion (``hitogata synth
procedural:NAME``).

How the motions are built:

- Every hinge follows key values joined by minimum-jerk (quintic smoothstep) blends,
  which start and end with zero velocity and acceleration, so the curves are C2 and
  inverse-dynamics torques stay bounded.
- The root height puts the lowest point of the body's geoms on the floor (z = 0),
  smoothed over a few hundredths of a second and raised locally wherever the
  smoothing dug into the floor, so nothing sinks below it (by more than a few
  millimetres). Where the support passes from one limb to another at a corner (the
  cartwheel's hand placements) the smoothed body hovers for a frame or two.
- A support foot that must not slide (the kick's) is pinned by moving the root.
- The jump is built differently, since a flight phase needs a ballistic root: the root
  height is designed (quintic push, parabola, mirrored landing) and the legs solved
  from it by two-link inverse kinematics with the sole's lowest corner on the floor.

Hinge signs (checked on renders): for a hanging limb a negative ``_y`` swings it
forward (hip and shoulder flexion), a negative ``elbow_y`` and a positive ``knee_y``
bend the joint; a positive ``shoulder_l_x`` / ``hip_l_x`` moves the left limb out to the
side (the right one needs a negative value); a positive ``torso_z`` turns the chest to
the left (right shoulder forward); a positive ``torso_y`` bends forward. The body's
foot is rigid on the shank (there is no ankle joint): a shank that leans forward points
the toes down, so crouches keep the shank near vertical or stand on the toes.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence

import mujoco
import numpy as np
from scipy.ndimage import gaussian_filter1d, maximum_filter1d
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from bodymodel.body import Body, get_body
from bodymodel.errors import InputError
from bodymodel.kinematics import end_points, joint_centres
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES, NQ

GRAVITY_MPS2 = 9.81
_SETTLE_SMOOTH_S = 0.04
"""Standard deviation (s) of the smoothing of the floor-contact root height."""

Keys = Sequence[tuple[float, float]]
"""Key values of one curve: (time in s, value) pairs, times increasing."""


# --- curves ---------------------------------------------------------------------------


def min_jerk(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk blend ``10 s^3 - 15 s^4 + 6 s^5`` of ``s`` clipped to [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def cruise(s: np.ndarray, ramp: float = 0.3) -> np.ndarray:
    """Progress 0 -> 1 over ``s`` in [0, 1] at a constant rate but for minimum-jerk
    speed-up and slow-down ramps over the first and last ``ramp`` (0 < ramp <= 0.5).

    The rate is C2 and peaks at ``1 / (1 - ramp)`` times the mean (1.875 for a
    plain minimum-jerk curve).
    """
    r = float(ramp)
    if not 0 < r <= 0.5:
        raise ValueError(f"ramp must be within (0, 0.5], got {ramp}")
    s = np.clip(s, 0.0, 1.0)

    def ramp_integral(x: np.ndarray) -> np.ndarray:
        return r * (2.5 * x**4 - 3.0 * x**5 + x**6)  # of min_jerk(u / r) from 0 to x r

    out = np.where(s < r, ramp_integral(s / r), 0.5 * r + (s - r))
    out = np.where(s > 1 - r, (1 - r) - ramp_integral((1 - s) / r), out)
    return out / (1 - r)


def keyed(t: np.ndarray, keys: Keys) -> np.ndarray:
    """(T,) values through key values, joined by minimum-jerk blends.

    Args:
        t: (T,) times (s).
        keys: (time s, value) pairs with increasing times; before the first key the
            curve holds the first value, after the last key the last.

    Each segment starts and ends at rest (zero velocity and acceleration), so the
    curve is C2 and never leaves the range of its key values.
    """
    times = np.array([k[0] for k in keys], dtype=np.float64)
    values = np.array([k[1] for k in keys], dtype=np.float64)
    if len(times) == 1:
        return np.full(np.shape(t), values[0])
    if np.any(np.diff(times) <= 0):
        raise ValueError(f"key times must increase, got {times}")
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    s = (t - times[i]) / (times[i + 1] - times[i])
    return values[i] + (values[i + 1] - values[i]) * min_jerk(s)


def _quintic(t: np.ndarray, t0: float, t1: float, start: Sequence[float],
             end: Sequence[float]) -> np.ndarray:  # fmt: skip
    """(T,) quintic from ``start`` = (p, v, a) at ``t0`` to ``end`` at ``t1`` (t clipped)."""
    d = t1 - t0
    p0, v0, a0 = start
    p1, v1, a1 = end
    m = np.array(
        [[d**3, d**4, d**5], [3 * d**2, 4 * d**3, 5 * d**4], [6 * d, 12 * d**2, 20 * d**3]]
    )
    rhs = np.array([p1 - (p0 + v0 * d + a0 * d * d / 2), v1 - (v0 + a0 * d), a1 - a0])
    c3, c4, c5 = np.linalg.solve(m, rhs)
    s = np.clip(t, t0, t1) - t0
    return p0 + v0 * s + a0 / 2 * s**2 + c3 * s**3 + c4 * s**4 + c5 * s**5


class _Pose:
    """The 30 hinge curves of a motion, set by name from key values in degrees."""

    def __init__(self, t: np.ndarray) -> None:
        self.t = t
        self.hinges = np.zeros((len(t), len(HINGE_NAMES)))

    def set(self, hinge: str, keys_deg: Keys | float) -> None:
        if isinstance(keys_deg, (int, float)):
            keys_deg = [(0.0, float(keys_deg))]
        self.hinges[:, HINGE_NAMES.index(hinge)] = np.deg2rad(keyed(self.t, keys_deg))

    def both(self, joint: str, axis: str, keys_deg: Keys | float) -> None:
        """The left joint with ``keys_deg``, the right mirrored (x and z negated)."""
        self.set(f"{joint}_l_{axis}", keys_deg)
        sign = 1.0 if axis == "y" else -1.0
        right = sign * self.hinges[:, HINGE_NAMES.index(f"{joint}_l_{axis}")]
        self.hinges[:, HINGE_NAMES.index(f"{joint}_r_{axis}")] = right


# --- floor contact --------------------------------------------------------------------


def lowest_points(body: Body, qpos: np.ndarray) -> np.ndarray:
    """(T,) height (m) of the lowest point of the body's geoms in each pose.

    Exact for the body's boxes (feet, hands), cylinders and ellipsoid (head).
    """
    q = np.atleast_2d(np.asarray(qpos, dtype=np.float64))
    model = body.model
    data = mujoco.MjData(model)
    geoms = np.flatnonzero(model.geom_bodyid > 0)
    types = model.geom_type[geoms]
    size = model.geom_size[geoms]
    box = types == mujoco.mjtGeom.mjGEOM_BOX
    cyl = types == mujoco.mjtGeom.mjGEOM_CYLINDER
    ell = types == mujoco.mjtGeom.mjGEOM_ELLIPSOID
    out = np.empty(len(q))
    for f in range(len(q)):
        data.qpos[:] = q[f]
        mujoco.mj_kinematics(model, data)
        z = data.geom_xpos[geoms, 2]
        rz = data.geom_xmat[geoms].reshape(-1, 3, 3)[:, 2, :]  # world z of each local axis
        low = np.full(len(geoms), np.inf)
        low[box] = z[box] - np.abs(rz[box] * size[box]).sum(1)
        c = np.clip(np.abs(rz[cyl, 2]), 0.0, 1.0)
        low[cyl] = z[cyl] - c * size[cyl, 1] - np.sqrt(1.0 - c * c) * size[cyl, 0]
        low[ell] = z[ell] - np.sqrt(((rz[ell] * size[ell]) ** 2).sum(1))
        out[f] = low.min()
    return out


def _settle(body: Body, qpos: np.ndarray, fps: float,
            smooth_s: float = _SETTLE_SMOOTH_S) -> np.ndarray:  # fmt: skip
    """qpos with root heights that keep the lowest geom on the floor, smoothly.

    The exact contact height has corners where the support passes from one limb to
    another; it is smoothed, then raised locally (a smoothed running maximum of the
    shortfall) wherever the smoothing dug below it, so that nothing enters the floor.
    """
    q = np.array(qpos)
    need = q[:, 2] - lowest_points(body, q)  # root height that puts the lowest point at 0
    sigma = smooth_s * fps
    width = 2 * math.ceil(2 * sigma) + 1
    z = gaussian_filter1d(need, sigma, mode="nearest")
    for _ in range(4):
        short = np.maximum(need - z, 0.0)
        if short.max() < 1e-4:
            break
        z = z + gaussian_filter1d(maximum_filter1d(short, width, mode="nearest"), sigma,
                                  mode="nearest")  # fmt: skip
    q[:, 2] = z + max(float((need - z).max()), 0.0)
    return q


def _number(name: str, value: object) -> float:
    """``value`` as a finite float, or an InputError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise InputError(f"{name} must be finite, got {value}")
    return float(value)


def _pin(body: Body, qpos: np.ndarray, end: str) -> np.ndarray:
    """qpos with the root moved horizontally so that a segment end (a name of
    :func:`bodymodel.kinematics.end_points`) stays where it is in the first frame."""
    q = np.array(qpos)
    point = end_points(body, q)[end]
    q[:, :2] -= point[:, :2] - point[0, :2]
    return q


def _check(fps: float, body: Body | None) -> Body:
    if _number("fps", fps) < 10:
        raise InputError(f"fps must be at least 10 for these fast motions, got {fps}")
    if body is not None and not isinstance(body, Body):
        raise InputError(f"body must be a bodymodel.body.Body, got {type(body).__name__}")
    return body or get_body()


def _times(duration_s: float, fps: float) -> np.ndarray:
    if not 0 < _number("duration_s", duration_s) <= 600:
        raise InputError(f"duration_s must be within (0, 600] s, got {duration_s}")
    n = max(round(duration_s * fps), 2)
    return np.arange(n) / fps


def _qpos(t: np.ndarray, pose: _Pose, euler_zyx: np.ndarray | None = None) -> np.ndarray:
    """(T, 37) with the root at the origin, its orientation from intrinsic z-y-x angles."""
    q = np.zeros((len(t), NQ))
    if euler_zyx is None:
        euler_zyx = np.zeros((len(t), 3))
    q[:, 3:7] = Rotation.from_euler("ZYX", euler_zyx).as_quat(scalar_first=True)
    q[:, 7:] = pose.hinges
    return q


def _guard(p: _Pose, keys_shoulder_y: Keys | float = -45.0) -> None:
    """Both fists up in front of the chin (a boxing guard)."""
    p.both("shoulder", "y", keys_shoulder_y)
    p.both("shoulder", "x", 12.0)
    p.both("shoulder", "z", -25.0)
    p.both("elbow", "y", -130.0)


# --- the motions ----------------------------------------------------------------------


def spin(turns: float = 2.0, *, duration_s: float = 4.0, fps: float = 30.0,
         body: Body | None = None) -> Motion:  # fmt: skip
    """Standing turn on the spot about the vertical axis (a pirouette-like spin).

    In the first 15 % of the time the body bends its knees to 20 deg (hips -20 deg:
    shanks vertical, feet flat) and lifts its arms 40 deg out to the sides with the
    elbows at -30 deg; between 10 % and 90 % the root turns by ``turns`` * 360 deg
    (positive: to the left, counter-clockwise seen from above) along a minimum-jerk
    curve, peak rate ``1.875 * turns * 360 / (0.8 duration_s)`` deg/s (422 deg/s by
    default), the head turned up to 20 deg ahead in proportion to the rate; in the
    last 15 % it stands up again. The feet turn on the spot about the pelvis axis.

    Args:
        turns: number of full turns (finite, |turns| <= 10).
        duration_s: length (s); the motion has ``round(duration_s * fps)`` frames
            (120 by default).
        fps: frame rate (Hz, >= 10).
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = _check(fps, body)
    if abs(_number("turns", turns)) > 10:
        raise InputError(f"turns must be within [-10, 10], got {turns}")
    t = _times(duration_s, fps)
    d = float(duration_s)  # key times in fractions of it, the same at every rate
    p = _Pose(t)
    ramp = [(0.0, 0.0), (0.15 * d, 1.0), (0.85 * d, 1.0), (d, 0.0)]
    p.both("shoulder", "x", [(k, 40.0 * v) for k, v in ramp])
    p.both("elbow", "y", [(k, -30.0 * v) for k, v in ramp])
    p.both("knee", "y", [(k, 20.0 * v) for k, v in ramp])
    p.both("hip", "y", [(k, -20.0 * v) for k, v in ramp])
    s = (t - 0.1 * d) / (0.8 * d)
    yaw = 2 * np.pi * turns * min_jerk(s)
    # the head turns ahead of the body, in proportion to the turning rate (the
    # minimum-jerk rate 30 s^2 (1 - s)^2 over its peak 30 / 16)
    s = np.clip(s, 0.0, 1.0)
    lead = np.sign(turns) * 16.0 * s**2 * (1.0 - s) ** 2
    p.hinges[:, HINGE_NAMES.index("neck_z")] = np.deg2rad(20.0) * lead
    euler = np.column_stack([yaw, np.zeros_like(t), np.zeros_like(t)])
    q = _settle(body, _qpos(t, p, euler), fps)
    return Motion.from_qpos(q, fps, body.params)


def _hull_perimeter(body: Body, q: np.ndarray) -> float:
    """Perimeter (m) of the convex hull of one pose's geom extremities in the y-z plane."""
    pts = np.concatenate(
        [joint_centres(body, q)[0], np.array([v[0] for v in end_points(body, q).values()])]
    )
    hull = ConvexHull(pts[:, 1:3])
    return float(hull.area)  # in 2-D, scipy's "area" is the perimeter


def cartwheel(*, duration_s: float = 3.0, fps: float = 30.0, body: Body | None = None) -> Motion:
    """A cartwheel to the body's right: a full roll about the forward axis.

    In the first 18 % of the time the arms rise sideways to 165 deg of abduction and the
    legs open to 40 deg each (knees 5 deg); between 15 % and 85 % the root rolls by
    360 deg about its forward (x) axis (:func:`cruise` with 0.3 ramps: a steady
    248 deg/s by default) while travelling along -y, the body's right, by the
    perimeter of the star-shaped pose in its frontal plane (5.5 m), as a wheel rolls
    without slipping; in the last 18 % it closes back to standing, facing +x all the
    while. The support passes from the right foot to the right hand, the left hand,
    the left foot and back to both feet. The pose is rigid, so at each hand-foot
    transfer the pelvis would drop and rise at a corner; the smoothing of the root
    height leaves the body up to 0.15 m above the floor for a frame or two there.

    Args:
        duration_s: length (s); ``round(duration_s * fps)`` frames (90 by default).
        fps: frame rate (Hz, >= 10).
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = _check(fps, body)
    t = _times(duration_s, fps)
    d = float(duration_s)
    p = _Pose(t)
    ramp = [(0.0, 0.0), (0.18 * d, 1.0), (0.82 * d, 1.0), (d, 0.0)]
    p.both("shoulder", "x", [(k, 165.0 * v) for k, v in ramp])
    p.both("elbow", "y", [(k, -5.0 * v) for k, v in ramp])
    p.both("hip", "x", [(k, 40.0 * v) for k, v in ramp])
    p.both("knee", "y", [(k, 5.0 * v) for k, v in ramp])
    p.set("neck_x", [(k, 10.0 * v) for k, v in ramp])  # looks towards the leading hand
    roll = 2 * np.pi * cruise((t - 0.15 * d) / (0.7 * d), 0.3)
    euler = np.column_stack([np.zeros_like(t), np.zeros_like(t), roll])
    q = _qpos(t, p, euler)
    star = q[np.argmin(np.abs(t - 0.5 * d))].copy()
    star[3:7] = [1.0, 0.0, 0.0, 0.0]
    travel = _hull_perimeter(body, star)
    q[:, 1] = -travel * roll / (2 * np.pi)
    # a little more smoothing: the support passes between limbs at sharp corners
    q = _settle(body, q, fps, smooth_s=0.05)
    return Motion.from_qpos(q, fps, body.params)


def punch(*, fps: float = 30.0, body: Body | None = None) -> Motion:
    """A boxing stance, a fast right straight punch, then a left one.

    65 frames at 30 fps (2.17 s; other rates keep the timing in seconds). Orthodox
    stance throughout: pelvis turned 20 deg to the right, left foot forward (hip -25,
    knee 25 deg, shank vertical), right foot back on its toes (hip +10, knee 25 deg),
    chest 10 deg forward, chin tucked, both fists up at the chin (shoulder flexion -45,
    abduction 12, internal rotation 25, elbow -130 deg). From frame 10 the right arm
    extends in 5 frames: elbow -130 -> -3 deg, shoulder -45 -> -98 deg (with the chest
    leaning 10 deg the arm ends horizontal), the chest turning 20 deg to the left so
    the fist goes straight along +x; it holds 3 frames and comes back in 9. From frame
    33 the left arm does the same, the chest turning 5 deg back towards square (the
    jab goes 15 deg to the right of +x). Minimum-jerk blends: the elbow's
    peak rate is 1.875 * 127 deg / (5 / 30 s) = 1430 deg/s.

    Args:
        fps: frame rate (Hz, >= 10); the timing is in seconds.
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = _check(fps, body)
    f = 1.0 / 30.0  # key times are written in frames of a 30 fps clip
    t = _times(65 * f, fps)
    p = _Pose(t)
    p.set("hip_l_y", -25.0)
    p.set("knee_l_y", 25.0)
    p.set("hip_r_y", 10.0)
    p.set("knee_r_y", 25.0)
    p.both("hip", "x", 6.0)
    p.set("torso_y", 10.0)
    p.set("neck_y", 10.0)
    _guard(p)
    # right straight: frames 10-15 out, 18-27 back; left: 33-38 out, 41-50 back
    right = [(10 * f, 0.0), (15 * f, 1.0), (18 * f, 1.0), (27 * f, 0.0)]
    left = [(33 * f, 0.0), (38 * f, 1.0), (41 * f, 1.0), (50 * f, 0.0)]

    def blend(keys: Keys, rest: float, hit: float) -> list[tuple[float, float]]:
        return [(k, rest + (hit - rest) * v) for k, v in keys]

    p.set("elbow_r_y", blend(right, -130.0, -3.0))
    p.set("shoulder_r_y", blend(right, -45.0, -98.0))
    p.set("shoulder_r_x", blend(right, -12.0, 8.0))
    p.set("shoulder_r_z", blend(right, 25.0, 0.0))
    p.set("elbow_l_y", blend(left, -130.0, -3.0))
    p.set("shoulder_l_y", blend(left, -45.0, -98.0))
    p.set("shoulder_l_x", blend(left, 12.0, -8.0))
    p.set("shoulder_l_z", blend(left, -25.0, 0.0))
    p.hinges[:, HINGE_NAMES.index("torso_z")] = np.deg2rad(
        keyed(t, blend(right, 0.0, 20.0)) + keyed(t, blend(left, 0.0, 5.0))
    )
    euler = np.column_stack([np.full(len(t), np.deg2rad(-20.0)), np.zeros((len(t), 2))])
    q = _settle(body, _qpos(t, p, euler), fps)
    return Motion.from_qpos(q, fps, body.params)


def kick(*, fps: float = 30.0, body: Body | None = None) -> Motion:
    """A front kick with the right leg, arms in a guard.

    70 frames at 30 fps (2.33 s; other rates keep the timing in seconds). From a
    stance on soft knees (15 deg, hips -15 deg, feet flat) the right knee comes up
    over frames 8-22 (hip flexion -80 deg, knee 100 deg), the shank snaps out in 5
    frames (knee 100 -> 10 deg, hip -85 deg; peak knee rate 1010 deg/s), holds 3
    frames, re-chambers in 8 and the foot is back down at frame 52. The chest leans
    back 10 deg and the support knee bends to 20 deg while the leg is up; the left
    fist comes forward (shoulder -60 deg), the right one back (-20 deg).

    Args:
        fps: frame rate (Hz, >= 10); the timing is in seconds.
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = _check(fps, body)
    f = 1.0 / 30.0
    t = _times(70 * f, fps)
    p = _Pose(t)
    p.set("hip_r_y", [(8 * f, -15.0), (22 * f, -80.0), (27 * f, -85.0), (30 * f, -85.0),
                      (38 * f, -80.0), (52 * f, -15.0)])  # fmt: skip
    p.set("knee_r_y", [(8 * f, 15.0), (22 * f, 100.0), (27 * f, 10.0), (30 * f, 10.0),
                       (38 * f, 100.0), (52 * f, 15.0)])  # fmt: skip
    support = [(6 * f, 15.0), (20 * f, 20.0), (42 * f, 20.0), (54 * f, 15.0)]
    p.set("knee_l_y", support)
    p.set("hip_l_y", [(k, -v) for k, v in support])
    p.set("torso_y", [(8 * f, 5.0), (22 * f, -10.0), (38 * f, -10.0), (52 * f, 5.0)])
    p.set("neck_y", [(8 * f, 0.0), (22 * f, 12.0), (38 * f, 12.0), (52 * f, 0.0)])
    _guard(p)
    p.set("shoulder_l_y", [(8 * f, -45.0), (24 * f, -60.0), (38 * f, -60.0), (52 * f, -45.0)])
    p.set("shoulder_r_y", [(8 * f, -45.0), (24 * f, -20.0), (38 * f, -20.0), (52 * f, -45.0)])
    q = _pin(body, _qpos(t, p), "ankle_l")  # the support foot stays where it is
    q = _settle(body, q, fps)
    return Motion.from_qpos(q, fps, body.params)


_TAKEOFF_HIP = (-0.14, 0.86)
"""Jump take-off: the hip this far forward of and above the ankle, in leg lengths (thigh
plus shank), knees at 59 deg for the default body."""
_FLIGHT_HIP = 0.976
"""Jump flight: the hip this far above the ankle, in leg lengths (knees at 19 deg)."""


class _Leg:
    """Sagittal two-link leg with its rigid foot: the hip relative to the ankle, and the
    height of the ankle above the floor when the foot's lowest corner touches it."""

    def __init__(self, body: Body) -> None:
        g = body.geometry
        self.a, self.b, self.ankle = g.thigh, g.shank, g.ankle_height
        self.toe, self.heel = 0.8 * g.foot, -0.2 * g.foot  # ahead of / behind the ankle
        self.length = g.thigh + g.shank

    def ik(self, hx: np.ndarray, hz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World pitch (rad, about +y) of the thigh and the shank for a hip at ``hx``
        forward and ``hz`` above the ankle (m), knee forward."""
        a, b = self.a, self.b
        r = np.hypot(hx, hz)
        beta = np.arccos(np.clip((b * b + r * r - a * a) / (2 * b * r), -1.0, 1.0))
        shank = np.arctan2(hx, hz) + beta
        thigh = np.arctan2(hx - b * np.sin(shank), hz - b * np.cos(shank))
        return thigh, shank

    def fk(self, thigh: np.ndarray, shank: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hip forward of and above the ankle (m) for world pitches (rad)."""
        hx = self.b * np.sin(shank) + self.a * np.sin(thigh)
        hz = self.b * np.cos(shank) + self.a * np.cos(thigh)
        return hx, hz

    def ankle_height(self, shank: np.ndarray) -> np.ndarray:
        """Ankle above the floor (m) with the lowest sole corner on it."""
        s = np.sin(shank)
        return np.maximum(self.toe * s, self.heel * s) + self.ankle * np.cos(shank)

    def root_height(self, hx: np.ndarray, hz: np.ndarray) -> np.ndarray:
        return hz + self.ankle_height(self.ik(hx, hz)[1])


def jump(height_m: float = 0.3, *, fps: float = 30.0, body: Body | None = None) -> Motion:
    """A counter-movement jump on the spot: crouch, take off, fly, land, stand up.

    100 frames at 30 fps by default. After 0.6 s standing the body crouches in 0.65 s
    (knees to 90 deg with the shanks 18 deg forward, so it sinks onto the balls of its
    feet with the heels up; hips to -92 deg with the pelvis tilted 20 deg forward and
    the chest 30 deg more; the pelvis drops from 0.93 to 0.68 m and moves 0.25 m
    back) while the arms swing back to +50 deg. A push of 0.16 s then lifts the pelvis
    0.21 m and it leaves the floor at ``sqrt(2 g height_m)`` upwards (2.43 m/s by
    default) with the knees at 59 deg; in the air they straighten to 19 deg within
    0.05 s, the arms swing forward and up to -150 deg and the pelvis
    rises ``height_m`` above its take-off height (the jump height of a flight-time
    measurement; the feet clear the floor by 0.26 m by default). The landing is the
    take-off played backwards: the second half mirrors the first in time about the
    apex, so the body lands where it took off.

    On the floor the root height is a designed C2 curve (the crouch, then a quintic
    push that ends with the flight's velocity and acceleration -g, then the parabola)
    and the legs are solved for it by two-link inverse kinematics with the sole's
    lowest corner (the toes, once the heels are up) on the floor.

    Args:
        height_m: rise of the pelvis from take-off to the apex (m, 0.05 to 0.6).
        fps: frame rate (Hz, >= 10).
        body: the body (default :func:`bodymodel.body.get_body`).
    """
    body = _check(fps, body)
    if not 0.05 <= _number("height_m", height_m) <= 0.6:
        raise InputError(f"height_m must be within [0.05, 0.6] m, got {height_m}")
    leg = _Leg(body)
    g = GRAVITY_MPS2
    v0 = math.sqrt(2 * g * height_m)
    t_crouch = 1.25  # the bottom of the crouch (s), after 0.6 s standing and 0.65 s down
    # the crouch: shank and knee angles (rad), the hip behind the ankle
    crouch_shank, crouch_knee = np.deg2rad(18.0), np.deg2rad(90.0)
    hx_c, hz_c = leg.fk(np.array(crouch_shank - crouch_knee), np.array(crouch_shank))
    z_c = float(leg.root_height(hx_c, hz_c))
    hx_off, hz_off = (leg.length * k for k in _TAKEOFF_HIP)
    z_off = float(leg.root_height(np.array(hx_off), np.array(hz_off)))
    push = 0.9 * 2 * (z_off - z_c) / v0  # about the time a constant push would need
    t_off = t_crouch + push
    t_apex = t_off + v0 / g
    n = round(2 * t_apex * fps) + 1
    t_apex = (n - 1) / (2 * fps)  # the apex halfway between the first and last frame
    t_off = t_apex - v0 / g
    t_crouch = t_off - push
    t_stand = t_crouch - 0.65
    t = np.arange(n) / fps
    first = t <= t_apex + 1e-9
    th = t[first]

    # the crouch, in joint angles from standing (knees 3 deg), with the toe fixed
    knee = keyed(th, [(t_stand, np.deg2rad(3.0)), (t_crouch, crouch_knee)])
    shank = keyed(th, [(t_stand, 0.0), (t_crouch, crouch_shank)])
    hx, hz = leg.fk(shank - knee, shank)
    root_z = leg.root_height(hx, hz)
    # the push and the flight: hip path designed, legs from inverse kinematics
    up = th > t_crouch
    hx[up] = keyed(th[up], [(t_crouch, float(hx_c)), (t_off, hx_off)])
    z_push = _quintic(th, t_crouch, t_off, (z_c, 0.0, 0.0), (z_off, v0, -g))
    ballistic = z_off + v0 * (th - t_off) - g / 2 * (th - t_off) ** 2
    root_z[up] = np.where(th[up] <= t_off, z_push[up], ballistic[up])
    # on the floor, the hip height over the ankle solves root_height(hx, hz) = root_z
    # (monotone over the push)
    grid = np.linspace(float(hz_c) - 0.02, hz_off + 0.02, 4000)
    hx_keys = [(t_crouch, float(hx_c)), (t_off, hx_off)]

    def pushed(times: np.ndarray) -> np.ndarray:
        z = _quintic(times, t_crouch, t_off, (z_c, 0.0, 0.0), (z_off, v0, -g))
        x = keyed(times, hx_keys)
        out = np.empty(len(times))
        for i, (zi, xi) in enumerate(zip(z, x)):
            zs = leg.root_height(np.full_like(grid, xi), grid)
            if np.any(np.diff(zs) <= 0):
                raise RuntimeError("jump: the push leaves the range where the legs can be solved")
            out[i] = np.interp(zi, zs, grid)
        return out

    contact = up & (th <= t_off)
    hz[contact] = pushed(th[contact])
    # in the air the legs stop extending: the hip height over the ankle goes on from
    # its take-off rate and acceleration to _FLIGHT_HZ at rest, over the longest time
    # that does not overshoot (the knee stops within a few hundredths of a second)
    dt = 1e-3
    h2, h1, h0 = pushed(np.array([t_off - 2 * dt, t_off - dt, t_off]))
    rate, accel = (3 * h0 - 4 * h1 + h2) / (2 * dt), (h0 - 2 * h1 + h2) / dt**2
    top = _FLIGHT_HIP * leg.length
    fine = np.linspace(0.0, 1.0, 201)
    extend = 0.01
    for span in np.arange(0.01, min(0.3, t_apex - t_off), 0.002):
        curve = _quintic(t_off + span * fine, t_off, t_off + span, (hz_off, rate, accel),
                         (top, 0.0, 0.0))  # fmt: skip
        if curve.max() > top + 1e-6 or np.any(np.diff(curve) < -1e-9):
            break
        extend = span
    flying = th > t_off
    hz[flying] = _quintic(th[flying], t_off, t_off + extend, (hz_off, rate, accel),
                          (top, 0.0, 0.0))  # fmt: skip
    thigh, shank = leg.ik(hx, hz)

    p = _Pose(th)
    pitch = keyed(th, [(t_stand, 0.0), (t_crouch - 0.1, np.deg2rad(20.0)), (t_apex, 0.0)])
    for side in "lr":
        p.hinges[:, HINGE_NAMES.index(f"knee_{side}_y")] = shank - thigh
        p.hinges[:, HINGE_NAMES.index(f"hip_{side}_y")] = thigh - pitch
    p.set("torso_y", [(t_stand, 0.0), (t_crouch - 0.1, 30.0), (t_apex, 0.0)])
    p.set("neck_y", [(t_stand, 0.0), (t_crouch - 0.1, -25.0), (t_apex, 0.0)])
    p.both("shoulder", "y", [(t_stand, 0.0), (t_crouch, 50.0), (t_apex - 0.05, -150.0)])
    p.both("shoulder", "x", [(t_stand, 5.0), (t_crouch, 12.0), (t_apex, 15.0)])
    p.both("elbow", "y", [(t_stand, -10.0), (t_crouch, -25.0), (t_apex, -15.0)])
    euler = np.column_stack([np.zeros_like(th), pitch, np.zeros_like(th)])
    half = _qpos(th, p, euler)
    half[:, 0] = hx - hx[0]  # the ankles stay where they are
    half[:, 2] = root_z
    # the second half mirrors the first in time about the apex: frame j is frame n-1-j
    q = np.concatenate([half, half[n - 1 - np.arange(len(th), n)]])
    return Motion.from_qpos(q, fps, body.params)


PROCEDURAL: dict[str, Callable[..., Motion]] = {
    "spin": spin,
    "cartwheel": cartwheel,
    "punch": punch,
    "kick": kick,
    "jump": jump,
}
"""The procedural motions by name; each takes keyword ``fps`` and ``body``."""


def procedural(name: str, **options: object) -> Motion:
    """The procedural motion ``name`` (see :data:`PROCEDURAL`) with its options.

    Raises:
        InputError: naming the valid motions when ``name`` is unknown.
    """
    try:
        make = PROCEDURAL[name]
    except KeyError:
        raise InputError(
            f"unknown procedural motion {name!r}; valid names are {', '.join(PROCEDURAL)}"
        ) from None
    return make(**options)
