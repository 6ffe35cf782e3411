"""Initial estimate by splines (【0012】, eq. 10; docs/method.md, "Initial estimate by splines").

Every degree of freedom is a piecewise cubic Bezier curve over the frame number (the
curve parameter ``t`` is the frame number itself). Between two knots ``t_i < t_{i+1}``
the curve has four control values ``P_3i .. P_3i+3``; the knot values ``P_3i`` are the
keyframe values (fixed) or, after subdivision, free values between keyframes.

Hermite interpolation gives the inner control points from tangents at the knots:
``P_3i+1 = Q_i + h_i m_i / 3`` and ``P_3i+2 = Q_i+1 - h_i m_i+1 / 3`` with ``h_i`` the
knot spacing in frames. Eq. 10 is garbled in print; we read it as a
centred difference: ``m_i = (Q_i+1 - Q_i-1) / (t_i+1 - t_i-1)`` at inner knots and the
one-sided difference at the two ends. For a scalar curve "normalising" the tangent would
reduce it to a sign, so the slope keeps its magnitude (Catmull-Rom on uneven knots).

The curve is linear in its control values: ``q(frames) = B @ P`` with ``B`` a banded
(frames, 3n+1) matrix of Bernstein weights. This is what makes evaluation vectorised and
the optimiser's Jacobian sparse: a control value only touches the frames of the one or two
segments it belongs to.

Root orientation, any heading: the spline's own orientation ``R_b(t)`` is a rotation
spline through the keyframe orientations (:class:`scipy.spatial.transform.RotationSpline`,
cubic in the rotation vector of each step between keys, with continuous angular rate
and acceleration), and the three rotation channels are a correction ``v(t)`` relative to
it in the pelvis frame: ``R(t) = R_b(t) exp([v(t)]_x)``. ``v`` is zero at the keyframes
and everywhere on the initial estimate, so the optimiser moves a small vector whatever the
heading: spins through 720 degrees, cartwheels and rolls are as smooth to estimate as a
walk.

Which way round between two keyframes (:func:`turn_keys`): a step of more than 180
degrees looks, from its two ends, like the shorter step the other way. A spin at 8
degrees a frame with a keyframe every 15 frames has such steps, and the short way turns
the body backwards between them. So each step between keyframes is taken the short or
the long way round, whichever keeps the angular rate (in the world frame) closest to its
neighbours' (a Viterbi pass over the steps; a lone step, or a tie, takes the short way),
and a long step gets a key at its middle on the long way. Where the rates cannot tell
(steps of more than about 300 degrees while a spin speeds up and slows down) the
keyframes are too far apart for any spline (docs/benchmarks.md, the spin).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

from bodymodel.arrays import readonly
from bodymodel.errors import InputError
from bodymodel.rotations import continuous_quaternions
from bodymodel.skeleton import NQ, NV

N_CHANNELS = NV
"""Channels of a motion spline: root position (3, m), root rotation correction (3, rad, a
rotation vector in the pelvis frame relative to the spline's own orientation), 30 hinges
(rad): the order of ``DOF_NAMES``."""


def hermite_tangents(knots: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Tangents (slopes per frame) at the knots, eq. 10 as read in the module docstring.

    Args:
        knots: (n+1,) increasing frame numbers.
        values: (n+1, D) key values.

    Returns:
        (n+1, D) slopes (value units per frame).
    """
    t = np.asarray(knots, dtype=np.float64)
    q = np.asarray(values, dtype=np.float64)
    m = np.empty_like(q)
    if len(t) < 2:
        raise InputError("a spline needs at least two knots")
    m[0] = (q[1] - q[0]) / (t[1] - t[0])
    m[-1] = (q[-1] - q[-2]) / (t[-1] - t[-2])
    if len(t) > 2:
        m[1:-1] = (q[2:] - q[:-2]) / (t[2:] - t[:-2])[:, None]
    return m


def bernstein(s: np.ndarray) -> np.ndarray:
    """(F, 4) cubic Bernstein weights at curve parameters ``s`` (F,) in [0, 1]."""
    s = np.asarray(s, dtype=np.float64)[:, None]
    u = 1.0 - s
    return np.hstack([u**3, 3 * s * u**2, 3 * s**2 * u, s**3])


def de_casteljau(p: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    """Split one cubic Bezier segment at parameter ``s`` in (0, 1).

    Args:
        p: (4, D) control values.
        s: where to split.

    Returns:
        ``(left, right)``: (4, D) control values of the two halves; ``left[3] == right[0]``
        is the curve's value at ``s``.
    """
    p = np.asarray(p, dtype=np.float64)
    a = (1 - s) * p[:-1] + s * p[1:]
    b = (1 - s) * a[:-1] + s * a[1:]
    c = (1 - s) * b[:-1] + s * b[1:]
    left = np.stack([p[0], a[0], b[0], c[0]])
    right = np.stack([c[0], b[1], a[2], p[3]])
    return left, right


@dataclass(frozen=True)
class BezierSpline:
    """Piecewise cubic Bezier curves of D channels over the frame number.

    Attributes:
        knots: (n+1,) strictly increasing frame numbers.
        control: (3n+1, D) control values; rows ``3i`` are the knot values.
        key: (n+1,) bool, whether knot i carries a keyframe value (fixed by default).
    """

    knots: np.ndarray
    control: np.ndarray = field(repr=False)
    key: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.knots, dtype=np.float64)
        c = np.asarray(self.control, dtype=np.float64)
        if t.ndim != 1 or len(t) < 2 or np.any(np.diff(t) <= 0):
            raise InputError("spline knots must be at least two strictly increasing frames")
        if c.ndim != 2 or c.shape[0] != 3 * (len(t) - 1) + 1:
            raise InputError(
                f"control values must have shape ({3 * (len(t) - 1) + 1}, D), got {c.shape}"
            )
        key = np.asarray(self.key, dtype=bool)
        if key.shape != t.shape:
            raise InputError("key flags must have one entry per knot")
        object.__setattr__(self, "knots", readonly(t))
        object.__setattr__(self, "control", readonly(c))
        object.__setattr__(self, "key", readonly(key, bool))

    @classmethod
    def hermite(cls, knots: np.ndarray, values: np.ndarray) -> BezierSpline:
        """The Hermite spline through key values (every knot a keyframe).

        Args:
            knots: (n+1,) frame numbers.
            values: (n+1, D) key values.
        """
        t = np.asarray(knots, dtype=np.float64)
        q = np.asarray(values, dtype=np.float64)
        if q.ndim == 1:
            q = q[:, None]
        m = hermite_tangents(t, q)
        h = np.diff(t)[:, None]
        n = len(t) - 1
        c = np.empty((3 * n + 1, q.shape[1]))
        c[0::3] = q
        c[1::3] = q[:-1] + h * m[:-1] / 3.0
        c[2::3] = q[1:] - h * m[1:] / 3.0
        return cls(t, c, np.ones(len(t), bool))

    @property
    def n_segments(self) -> int:
        return len(self.knots) - 1

    @property
    def n_channels(self) -> int:
        return int(self.control.shape[1])

    @property
    def free_rows(self) -> np.ndarray:
        """(3n+1,) bool: control rows an optimiser may move (inner points, non-key knots)."""
        free = np.ones(len(self.control), bool)
        free[0::3] = ~self.key
        return free

    def segment_of(self, frames: np.ndarray) -> np.ndarray:
        """(F,) segment index of each frame (the last knot belongs to the last segment)."""
        f = np.asarray(frames, dtype=np.float64)
        if f.size and (f.min() < self.knots[0] - 1e-9 or f.max() > self.knots[-1] + 1e-9):
            raise InputError(
                f"frames {f.min():g}..{f.max():g} lie outside the spline's "
                f"{self.knots[0]:g}..{self.knots[-1]:g}"
            )
        return np.clip(np.searchsorted(self.knots, f, side="right") - 1, 0, self.n_segments - 1)

    def basis(self, frames: np.ndarray) -> np.ndarray:
        """(F, 3n+1) Bernstein weights so that ``values = basis @ control``."""
        f = np.asarray(frames, dtype=np.float64)
        seg = self.segment_of(f)
        s = (f - self.knots[seg]) / (self.knots[seg + 1] - self.knots[seg])
        out = np.zeros((len(f), len(self.control)))
        cols = 3 * seg[:, None] + np.arange(4)
        np.put_along_axis(out, cols, bernstein(s), axis=1)
        return out

    def evaluate(self, frames: np.ndarray) -> np.ndarray:
        """(F, D) curve values at frame numbers (F,)."""
        return self.basis(frames) @ self.control

    def with_control(self, control: np.ndarray) -> BezierSpline:
        """The same knots with other control values."""
        return BezierSpline(self.knots, control, self.key)

    def subdivide(self, frames: np.ndarray) -> BezierSpline:
        """Add knots at frame numbers by de Casteljau subdivision (the curve is unchanged).

        New knots are not keyframes: their values become free for the optimiser.
        Frames that already are knots, or lie outside the spline, are ignored.
        """
        knots = list(self.knots)
        ctrl = [self.control[3 * i : 3 * i + 4] for i in range(self.n_segments)]
        key = list(self.key)
        for f in sorted(float(x) for x in np.atleast_1d(frames)):
            if not knots[0] < f < knots[-1] or np.min(np.abs(np.array(knots) - f)) < 1e-9:
                continue
            i = int(np.searchsorted(knots, f)) - 1
            s = (f - knots[i]) / (knots[i + 1] - knots[i])
            left, right = de_casteljau(ctrl[i], s)
            ctrl[i : i + 1] = [left, right]
            knots.insert(i + 1, f)
            key.insert(i + 1, False)
        c = np.vstack([ctrl[0]] + [seg[1:] for seg in ctrl[1:]])
        return BezierSpline(np.array(knots), c, np.array(key))

    def subdivide_every(self, step: float) -> BezierSpline:
        """Subdivide so that no segment is longer than ``step`` frames (evenly inside each)."""
        new = []
        for a, b in zip(self.knots[:-1], self.knots[1:]):
            k = int(np.ceil((b - a) / step - 1e-9))
            new.extend(a + (b - a) * np.arange(1, k) / k)
        return self.subdivide(np.array(new))

    def frames_of_rows(self, rows: np.ndarray) -> list[tuple[float, float]]:
        """Frame interval (first, last knot) each control row influences."""
        out = []
        for r in np.asarray(rows):
            seg = int(r) // 3
            if r % 3 == 0:  # a knot value touches the segments on both sides
                lo = self.knots[max(seg - 1, 0)]
                hi = self.knots[min(seg + 1, self.n_segments)]
            else:
                lo, hi = self.knots[seg], self.knots[seg + 1]
            out.append((float(lo), float(hi)))
        return out


def turn_keys(frames: np.ndarray, quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The keys of the base orientation: the keyframes', plus one in the middle of every
    step that turns the long way round (see the module docstring).

    Each step ``k`` between keyframes turns by ``phi_k`` (its rotation vector, at most
    180 degrees) or by ``phi_k - 2 pi phi_k / |phi_k|`` (the same end, the other way
    round). The choice minimises the sum over neighbouring steps of
    ``|w_k+1 - w_k|^2 / ((h_k + h_k+1) / 2)`` with ``w_k = R_k phi_k / h_k`` the world
    angular rate (rad per frame) and ``h_k`` the step's frames (the squared angular
    acceleration over time), plus ``|w_k|^2 h_k / mean(h)^2`` over the steps (the squared
    rate over time): taking every step the other way changes every rate by the same
    turn per step and leaves the accelerations as they were, and of two such readings
    the slower is the one a body turns.

    Args:
        frames: (K,) increasing frame numbers.
        quat: (K, 4) unit quaternions w x y z.

    Returns:
        ``(frames, quat)`` with a key added in each long step: (K + L,) and (K + L, 4).
    """
    t = np.asarray(frames, dtype=np.float64)
    rot = Rotation.from_quat(quat, scalar_first=True)
    if len(t) < 3:
        return t, np.asarray(quat, dtype=np.float64)
    phi = (rot[:-1].inv() * rot[1:]).as_rotvec()  # (G, 3), body frame at the step's start
    ang = np.linalg.norm(phi, axis=1)
    unit = phi / np.maximum(ang, 1e-12)[:, None]
    steps = np.stack([phi, phi - 2.0 * np.pi * unit], 1)  # (G, 2, 3): short, long
    h = np.diff(t)
    rates = np.einsum("gij,gsj->gsi", rot[:-1].as_matrix(), steps) / h[:, None, None]
    # Viterbi over the steps, two states each (0 short, 1 long)
    speed = (rates * rates).sum(-1) * h[:, None] / np.mean(h) ** 2  # (G, 2)
    cost = speed[0].copy()
    back = np.zeros((len(h), 2), np.int64)
    for g in range(1, len(h)):
        d = rates[g - 1][:, None, :] - rates[g][None, :, :]  # (prev, cur, 3)
        total = cost[:, None] + (d * d).sum(-1) / (0.5 * (h[g - 1] + h[g])) + speed[g][None, :]
        back[g] = np.argmin(total, axis=0)  # argmin takes the short way on a tie
        cost = total[back[g], [0, 1]]
    way = np.zeros(len(h), np.int64)
    way[-1] = int(np.argmin(cost))
    for g in range(len(h) - 1, 0, -1):
        way[g - 1] = back[g, way[g]]
    long = np.flatnonzero((way == 1) & (ang > 1e-9))
    if not len(long):
        return t, rot.as_quat(scalar_first=True)
    mid_t = 0.5 * (t[long] + t[long + 1])
    mid = rot[long] * Rotation.from_rotvec(0.5 * steps[long, 1])
    order = np.argsort(np.concatenate([t, mid_t]), kind="stable")
    all_q = np.concatenate([rot.as_quat(scalar_first=True), mid.as_quat(scalar_first=True)])
    return np.concatenate([t, mid_t])[order], all_q[order]


@dataclass(frozen=True)
class MotionSpline:
    """A whole-body motion as one 36-channel Bezier spline on a rotation spline of the root.

    Channels follow ``DOF_NAMES``: root position (m), root rotation correction relative
    to the base orientation (rad), 30 hinge angles (rad), so channel i is dof i of the
    model.

    Attributes:
        spline: the (3n+1, 36) Bezier spline over frame numbers.
        base_frames: (K,) frame numbers of the base orientation's keys.
        base_quat: (K, 4) unit quaternions w x y z at those frames: the root's base
            orientation ``R_b`` is the rotation spline through them.
    """

    spline: BezierSpline
    base_frames: np.ndarray = field(repr=False)
    base_quat: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        if self.spline.n_channels != N_CHANNELS:
            raise InputError(f"a motion spline needs {N_CHANNELS} channels")
        t = np.asarray(self.base_frames, dtype=np.float64)
        q = np.asarray(self.base_quat, dtype=np.float64)
        if t.ndim != 1 or len(t) < 2 or np.any(np.diff(t) <= 0) or q.shape != (len(t), 4):
            raise InputError(
                "the base orientation needs (K,) increasing frames and (K, 4) quaternions"
            )
        q = q / np.linalg.norm(q, axis=1, keepdims=True)
        object.__setattr__(self, "base_frames", readonly(t))
        object.__setattr__(self, "base_quat", readonly(q))
        base = RotationSpline(t, Rotation.from_quat(q, scalar_first=True))
        object.__setattr__(self, "_base", base)

    @classmethod
    def from_keyframes(cls, frames: np.ndarray, qpos: np.ndarray) -> MotionSpline:
        """The Hermite spline through keyframe poses.

        Args:
            frames: (K,) increasing keyframe numbers (K >= 2).
            qpos: (K, 37) keyframe poses.
        """
        qpos = np.asarray(qpos, dtype=np.float64)
        if len(frames) < 2:
            raise InputError(
                "an estimate needs at least two keyframes (the first and the last frame)"
            )
        values = np.hstack([qpos[:, 0:3], np.zeros((len(qpos), 3)), qpos[:, 7:]])
        base_t, base_q = turn_keys(np.asarray(frames), qpos[:, 3:7])
        return cls(BezierSpline.hermite(frames, values), base_t, base_q)

    def base_rotation(self, frames: np.ndarray) -> Rotation:
        """The spline's own root orientation ``R_b`` at frame numbers (F,)."""
        f = np.clip(np.asarray(frames, dtype=np.float64), self.base_frames[0], self.base_frames[-1])
        return self._base(f)  # type: ignore[attr-defined]

    def values_to_qpos(self, values: np.ndarray, frames: np.ndarray) -> np.ndarray:
        """(F, 37) qpos from (F, 36) channel values at frame numbers (F,)."""
        v = np.atleast_2d(values)
        q = np.empty((len(v), NQ))
        q[:, 0:3] = v[:, 0:3]
        rot = self.base_rotation(frames) * Rotation.from_rotvec(v[:, 3:6])
        q[:, 3:7] = continuous_quaternions(rot.as_quat(scalar_first=True))
        q[:, 7:] = v[:, 6:]
        return q

    def qpos_to_values(self, qpos: np.ndarray, frames: np.ndarray) -> np.ndarray:
        """(F, 36) channel values of poses (F, 37) at frame numbers (F,) (the inverse of
        :meth:`values_to_qpos`)."""
        q = np.atleast_2d(qpos)
        rot = Rotation.from_quat(q[:, 3:7], scalar_first=True)
        rv = (self.base_rotation(frames).inv() * rot).as_rotvec()
        return np.hstack([q[:, 0:3], rv, q[:, 7:]])

    def qpos(self, frames: np.ndarray) -> np.ndarray:
        """(F, 37) poses at frame numbers (F,)."""
        return self.values_to_qpos(self.spline.evaluate(frames), frames)

    def with_spline(self, spline: BezierSpline) -> MotionSpline:
        return MotionSpline(spline, self.base_frames, self.base_quat)

    def subdivide_every(self, step: float) -> MotionSpline:
        return self.with_spline(self.spline.subdivide_every(step))
