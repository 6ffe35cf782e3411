"""The building blocks of procedural motions: key-value curves, hinge poses, floor contact.

- Every hinge follows key values joined by minimum-jerk (quintic smoothstep) blends,
  which start and end with zero velocity and acceleration, so the curves are C2 and
  inverse-dynamics torques stay bounded (:func:`keyed`, :class:`KeyedPose`).
- The root height puts the lowest point of the body's geoms on the floor (z = 0),
  smoothed over a few hundredths of a second and raised locally wherever the
  smoothing dug into the floor, so nothing sinks below it (by more than a few
  millimetres) (:func:`settle`).
- A support foot that must not slide is pinned by moving the root (:func:`pin`).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence

import mujoco
import numpy as np
from scipy.ndimage import gaussian_filter1d, maximum_filter1d
from scipy.spatial.transform import Rotation

from bodymodel.body import Body, get_body
from bodymodel.errors import InputError
from bodymodel.kinematics import end_points
from bodymodel.skeleton import HINGE_NAMES, HINGES, NQ, ROOT_QUAT

GRAVITY_MPS2 = 9.81
"""Standard gravity (m/s^2)."""
SETTLE_SMOOTH_S = 0.04
"""Standard deviation (s) of the smoothing of the floor-contact root height."""

Keys = Sequence[tuple[float, float]]
"""Key values of one curve: (time in s, value) pairs, times increasing."""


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


def quintic(t: np.ndarray, t0: float, t1: float, start: Sequence[float],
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


class KeyedPose:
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


def settle(body: Body, qpos: np.ndarray, fps: float,
            smooth_s: float = SETTLE_SMOOTH_S) -> np.ndarray:  # fmt: skip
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


def number(name: str, value: object) -> float:
    """``value`` as a finite float, or an InputError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise InputError(f"{name} must be finite, got {value}")
    return float(value)


def pin(body: Body, qpos: np.ndarray, end: str) -> np.ndarray:
    """qpos with the root moved horizontally so that a segment end (a name of
    :func:`bodymodel.kinematics.end_points`) stays where it is in the first frame."""
    q = np.array(qpos)
    point = end_points(body, q)[end]
    q[:, :2] -= point[:, :2] - point[0, :2]
    return q


def checked_body(fps: float, body: Body | None) -> Body:
    """The body to build a motion for (the default body for None), the rate checked.

    Raises:
        InputError: a rate below 10 frames/s, or a body that is not a Body.
    """
    if number("fps", fps) < 10:
        raise InputError(f"fps must be at least 10 for these fast motions, got {fps}")
    if body is not None and not isinstance(body, Body):
        raise InputError(f"body must be a bodymodel.body.Body, got {type(body).__name__}")
    return body or get_body()


def frame_times(duration_s: float, fps: float) -> np.ndarray:
    """(T,) the frame times (s) of a motion ``duration_s`` long (at least 2 frames)."""
    if not 0 < number("duration_s", duration_s) <= 600:
        raise InputError(f"duration_s must be within (0, 600] s, got {duration_s}")
    n = max(round(duration_s * fps), 2)
    return np.arange(n) / fps


def pose_qpos(t: np.ndarray, pose: KeyedPose, euler_zyx: np.ndarray | None = None) -> np.ndarray:
    """(T, 37) with the root at the origin, its orientation from intrinsic z-y-x angles."""
    q = np.zeros((len(t), NQ))
    if euler_zyx is None:
        euler_zyx = np.zeros((len(t), 3))
    q[:, ROOT_QUAT] = Rotation.from_euler("ZYX", euler_zyx).as_quat(scalar_first=True)
    q[:, HINGES] = pose.hinges
    return q
