"""Joint velocities and accelerations of a motion by central differences (eqs 11-12).

【0013】 (docs/method.md): with the frame interval H (s),

    q'_f  = (q_{f+1} - q_{f-1}) / 2H,
    q''_f = (q_{f+1} - 2 q_f + q_{f-1}) / H^2,

defined for the frames f = 1 .. T-2. Both are written here through the half-step
velocities u_{f+1/2} = (q_{f+1} - q_f) / H, as q'_f = (u_{f+1/2} + u_{f-1/2}) / 2 and
q''_f = (u_{f+1/2} - u_{f-1/2}) / H: for the hinges and the root position that is the
formula above term by term; for the root orientation the half-step velocity is the
quaternion difference of ``mujoco.mj_differentiatePos`` (the rotation vector of
q_f^-1 q_{f+1} over H, in the pelvis frame), never a difference of Euler angles. The
rotation vector of a rotation is its own axis, so u_{f-1/2}, computed in the frame of
frame f-1, has the same coordinates in the frame of frame f, and the two half steps
combine in one frame. Both formulas are accurate to O(H^2) for the body-frame angular
velocity and its time derivative (what MuJoCo's qvel and qacc hold for a free joint).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import mujoco
import numpy as np

from bodymodel.arrays import readonly
from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.skeleton import (
    HINGE_DOF,
    HINGE_DOFS,
    HINGE_QPOS,
    HINGES,
    NQ,
    NV,
    ROOT_LINEAR,
    ROOT_POS,
)

_FREE_BODY_XML = """
<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body></worldbody></mujoco>
"""


@dataclass(frozen=True)
class Derivatives:
    """Poses with their velocities and accelerations at the frames where eqs 11-12 hold.

    Attributes:
        frames: (F,) int, the frame numbers 1 .. T-2 of the motion.
        qpos: (F, 37) the poses at those frames (m, unit quaternion w x y z, rad).
        qvel: (F, 36) velocities: root linear (m/s, world axes), root angular (rad/s,
            pelvis axes), 30 hinge rates (rad/s).
        qacc: (F, 36) accelerations, the time derivatives of ``qvel`` (m/s^2, rad/s^2).
        fps: frames per second of the motion (1/H).
    """

    frames: np.ndarray = field(repr=False)
    qpos: np.ndarray = field(repr=False)
    qvel: np.ndarray = field(repr=False)
    qacc: np.ndarray = field(repr=False)
    fps: float

    def __post_init__(self) -> None:
        n = len(self.frames)
        for name, width in (("qpos", NQ), ("qvel", NV), ("qacc", NV)):
            if np.shape(getattr(self, name)) != (n, width):
                raise InputError(f"{name} must have shape ({n}, {width})")
        object.__setattr__(self, "frames", readonly(self.frames, np.int64))
        for name in ("qpos", "qvel", "qacc"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        object.__setattr__(self, "fps", float(self.fps))

    @property
    def times(self) -> np.ndarray:
        """(F,) time of each frame (s)."""
        return self.frames / self.fps


@lru_cache(maxsize=1)
def _free_body_model() -> mujoco.MjModel:
    # a model holding only a free joint: mj_differentiatePos on 7 numbers, not 37
    return mujoco.MjModel.from_xml_string(_FREE_BODY_XML)


def root_half_step_velocities(qpos_root: np.ndarray, dt: float) -> np.ndarray:
    """Velocities of the free root between consecutive frames.

    Args:
        qpos_root: (T, 7) root position (m) and unit quaternion (w, x, y, z).
        dt: frame interval H (s).

    Returns:
        (T-1, 6) ``u_{f+1/2}``: linear velocity (m/s, world axes) and angular velocity
        (rad/s, pelvis axes of frame f) from frame f to f+1, by ``mj_differentiatePos``.
    """
    q = np.ascontiguousarray(qpos_root, dtype=np.float64)
    model = _free_body_model()
    out = np.empty((len(q) - 1, 6))
    for f in range(len(q) - 1):
        mujoco.mj_differentiatePos(model, out[f], dt, q[f], q[f + 1])
    return out


def central_differences(qpos: np.ndarray, fps: float) -> Derivatives:
    """Velocities and accelerations of a sequence of poses by eqs 11-12.

    Args:
        qpos: (T, 37) poses at a constant frame rate, T >= 3.
        fps: frames per second (1/H, 1/s).

    Returns:
        The poses, velocities and accelerations at frames 1 .. T-2.

    Raises:
        InputError: for fewer than 3 frames, a wrong shape or a bad rate.
    """
    q = np.asarray(qpos, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != NQ:
        raise InputError(f"qpos must have shape (frames, {NQ}), got {q.shape}")
    if len(q) < 3:
        raise InputError(
            f"central differences need at least 3 frames, got {len(q)} "
            "(velocities are defined for frames 1 .. T-2)"
        )
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"fps must be a positive number, got {fps}")
    h = 1.0 / fps
    half = np.empty((len(q) - 1, NV))
    half[:, :HINGE_DOF] = root_half_step_velocities(q[:, :HINGE_QPOS], h)
    half[:, HINGE_DOFS] = np.diff(q[:, HINGES], axis=0) / h
    qvel = 0.5 * (half[1:] + half[:-1])
    qacc = (half[1:] - half[:-1]) / h
    # the hinges and the root position straight from eqs 11-12, so that they are the
    # patent's formulas to the last bit rather than through the half steps
    lin = np.r_[ROOT_POS, HINGES]
    dof = np.r_[ROOT_LINEAR, HINGE_DOFS]
    qvel[:, dof] = (q[2:, lin] - q[:-2, lin]) / (2.0 * h)
    qacc[:, dof] = (q[2:, lin] - 2.0 * q[1:-1, lin] + q[:-2, lin]) / h**2
    return Derivatives(np.arange(1, len(q) - 1), q[1:-1], qvel, qacc, fps)


def motion_derivatives(motion: Motion) -> Derivatives:
    """:func:`central_differences` of a :class:`~bodymodel.motion.Motion` at its frame rate."""
    return central_differences(motion.qpos, motion.fps)
