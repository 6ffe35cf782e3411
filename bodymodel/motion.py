"""The ``Motion`` value: a pose per frame of the body, at a frame rate."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, Slerp

from bodymodel.anthropometry import BodyParams
from bodymodel.arrays import readonly
from bodymodel.errors import InputError
from bodymodel.limits import HINGE_LIMIT_RAD, ROOT_LIMIT_M, check_fps, check_motion_frames
from bodymodel.rotations import continuous_quaternions
from bodymodel.skeleton import HINGE_NAMES, HINGES, NQ, ROOT_POS, ROOT_QUAT

_QUAT_TOL = 1e-6


def _check_range(q: np.ndarray) -> None:
    """Refuse hinges beyond four turns and a root beyond 10 km (``q``: (T, 37), finite)."""
    hinges = np.abs(q[:, HINGES])
    if hinges.max(initial=0.0) > HINGE_LIMIT_RAD:
        f, j = np.unravel_index(int(np.argmax(hinges)), hinges.shape)
        raise InputError(
            f"hinge {HINGE_NAMES[j]} at frame {f} is {q[f, HINGES][j]:.4g} rad, more than "
            f"four turns ({HINGE_LIMIT_RAD:.4g} rad)"
        )
    root = np.abs(q[:, ROOT_POS])
    if root.max(initial=0.0) > ROOT_LIMIT_M:
        f = int(np.argmax(root.max(axis=1)))
        raise InputError(
            f"the root at frame {f} is {root[f].max():.4g} m from the origin, beyond "
            f"{ROOT_LIMIT_M:g} m"
        )


@dataclass(frozen=True)
class Motion:
    """A motion of the 30-DOF body.

    Attributes:
        qpos: (T, 37) float64, read-only: root position (m, world), root quaternion
            (w, x, y, z, unit), 30 hinge angles (rad) in ``HINGE_NAMES`` order.
        fps: frames per second (0.1 to 100,000, :data:`~bodymodel.limits.FPS_MOTION`).
        body: the subject the motion is for.
    """

    qpos: np.ndarray = field(repr=False)
    fps: float
    body: BodyParams = field(default_factory=BodyParams)

    def __post_init__(self) -> None:
        try:
            q = np.asarray(self.qpos, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError("a motion's qpos must be numbers") from None
        if q.ndim != 2 or q.shape[1] != NQ:
            raise InputError(f"a motion's qpos must have shape (frames, {NQ}), got {q.shape}")
        if q.shape[0] < 1:
            raise InputError("a motion needs at least one frame")
        bad = ~np.isfinite(q)
        if bad.any():
            f, c = np.argwhere(bad)[0]
            raise InputError(f"motion has a non-finite value (first at frame {f}, column {c})")
        _check_range(q)
        norms = np.linalg.norm(q[:, ROOT_QUAT], axis=1)
        if np.abs(norms - 1.0).max() > _QUAT_TOL:
            f = int(np.argmax(np.abs(norms - 1.0)))
            raise InputError(f"root quaternion of frame {f} is not unit (norm {norms[f]:.6g})")
        fps = check_fps(self.fps, "a motion's frame rate")
        object.__setattr__(self, "qpos", readonly(q))
        object.__setattr__(self, "fps", fps)

    @classmethod
    def from_qpos(cls, qpos: np.ndarray, fps: float, body: BodyParams | None = None) -> Motion:
        """A motion from qpos whose quaternions may be off unit length (they are normalised)."""
        try:
            q = np.array(qpos, dtype=np.float64, copy=True)
        except (TypeError, ValueError):
            raise InputError("a motion's qpos must be numbers") from None
        if q.ndim == 2 and q.shape[1] == NQ and np.isfinite(q[:, ROOT_QUAT]).all():
            n = np.linalg.norm(q[:, ROOT_QUAT], axis=1, keepdims=True)
            q[:, ROOT_QUAT] /= np.where(n > 0, n, 1.0)
            # a continuous sign, so that differences and interpolation take the short way
            q[:, ROOT_QUAT] = continuous_quaternions(q[:, ROOT_QUAT], positive_first=False)
        return cls(q, fps, body or BodyParams())

    @property
    def n_frames(self) -> int:
        return int(self.qpos.shape[0])

    @property
    def duration_s(self) -> float:
        """Time from the first to the last frame (s)."""
        return (self.n_frames - 1) / self.fps

    @property
    def times(self) -> np.ndarray:
        """(T,) time of each frame (s)."""
        return np.arange(self.n_frames) / self.fps

    @property
    def root_pos(self) -> np.ndarray:
        """(T, 3) root position (m)."""
        return self.qpos[:, ROOT_POS]

    @property
    def root_quat(self) -> np.ndarray:
        """(T, 4) root orientation, quaternion w x y z."""
        return self.qpos[:, ROOT_QUAT]

    @property
    def hinges(self) -> np.ndarray:
        """(T, 30) hinge angles (rad)."""
        return self.qpos[:, HINGES]

    def with_qpos(self, qpos: np.ndarray) -> Motion:
        """The same body and rate with other poses."""
        return Motion.from_qpos(qpos, self.fps, self.body)

    def with_hinges(self, hinges: np.ndarray) -> Motion:
        """The same root path with other hinge angles (T, 30) in rad."""
        q = np.array(self.qpos)
        q[:, HINGES] = hinges
        return Motion(q, self.fps, self.body)

    def frames(self, start: int, stop: int | None = None) -> Motion:
        """Frames ``start`` to ``stop`` (exclusive), as a motion."""
        sub = self.qpos[start:stop]
        if len(sub) == 0:
            raise InputError(f"frame range {start}:{stop} is empty for {self.n_frames} frames")
        return Motion(sub, self.fps, self.body)

    def resample(self, fps: float) -> Motion:
        """The motion at another frame rate over the same time span.

        Positions and hinge angles by cubic splines (not-a-knot), the root orientation
        by spherical linear interpolation of its quaternions.
        """
        fps = check_fps(fps)
        if self.n_frames < 2 or fps == self.fps:
            return Motion(self.qpos, fps, self.body)
        t = self.times
        n_float = np.floor(self.duration_s * fps + 1e-9) + 1
        check_motion_frames(n_float, f"the motion at {fps:g} fps")
        n_new = int(n_float)
        t_new = np.arange(n_new) / fps
        out = np.empty((n_new, NQ))
        cols = np.r_[ROOT_POS, HINGES]
        if self.n_frames >= 4:
            out[:, cols] = CubicSpline(t, self.qpos[:, cols], axis=0)(t_new)
        else:
            for c in cols:
                out[:, c] = np.interp(t_new, t, self.qpos[:, c])
        rots = Rotation.from_quat(self.qpos[:, ROOT_QUAT], scalar_first=True)
        out[:, ROOT_QUAT] = Slerp(t, rots)(t_new).as_quat(scalar_first=True)
        return Motion.from_qpos(out, fps, self.body)
