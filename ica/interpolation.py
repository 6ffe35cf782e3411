"""Storyboard interpolation (【0022】, Fig. 5): keyframe poses in, a motion out.

Modes:

- ``subspace`` (the patent's): each keyframe's signals are projected into the component
  space (their residual dropped), the points are joined by straight lines (or, with
  ``smooth``, a not-a-knot cubic spline) and mapped back with A y + C. The poses stay in
  the example motion's subspace; keyframes are met only up to their projection error,
  which :class:`Interpolation` reports.
- ``exact``: the same, plus the keyframes' residuals interpolated the same way, so that
  keyframes are met. Lines and splines are linear in the data and commute with the
  affine map A y + C, so this equals ``joint`` interpolation: it is kept to show that
  identity, not as another method.
- ``learned`` (ours): one learned Gaussian-process prior per independent component
  (:mod:`ica.priors`); the in-between of each component is its posterior mean through
  the keyframe values, falling back towards straight lines where the training motion
  says the prior knows nothing at this keyframe spacing. Residuals as in ``exact``.
- ``joint``: straight lines (or with ``smooth`` cubic splines) through the keyframes'
  signals directly, for comparison; needs no ICA.

Frames: the output motion has frames 0 .. the last keyframe's (retimed when the
result's frame rate differs from the storyboard's ``fps``); before the first keyframe
the first pose is held. Root: the root position is interpolated linearly (cubic with
``smooth``) between the keyframes that give one, the orientation by slerp between them;
before the first and after the last of those the nearest is held. When no keyframe gives
a root, the pelvis stays at the origin at the ICA's mean training height, facing x. When
the ICA's signals include root height or tilt, those come from the signal interpolation
(and every keyframe must then give a root).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, Slerp

from bodymodel.anthropometry import BodyParams
from bodymodel.errors import InputError
from bodymodel.limits import check_motion_frames
from bodymodel.motion import Motion
from bodymodel.poses import PoseSet
from bodymodel.skeleton import NQ, ROOT_POS, ROOT_QUAT
from ica.model import MotionICA
from ica.priors import ComponentPrior, choose_beta, condition, fit_priors
from ica.signals import SignalSpec, qpos_to_signals, signals_to_qpos

MODES = ("subspace", "exact", "learned", "joint")
_DEFAULT_FPS = 30.0
_DEFAULT_HEIGHT_M = 0.93


@dataclass(frozen=True)
class Interpolation:
    """A storyboard's in-between.

    Attributes:
        motion: the motion, frames 0 .. last keyframe.
        mode: one of ``MODES``.
        smooth: splines (True) or straight lines (False) where the mode uses them.
        keyframe_error: (K,) RMS over signals of (result - keyframe) at each keyframe
            (rad; 0 up to rounding except in ``subspace``, where it is the projection
            error).
        components: (T, m) component curves, or None for ``joint``.
        betas: per component the Wiener rate chosen (``learned`` only; inf = lines).
    """

    motion: Motion
    mode: str
    smooth: bool
    keyframe_error: np.ndarray = field(repr=False)
    components: np.ndarray | None = field(default=None, repr=False)
    betas: tuple[float, ...] | None = None

    @property
    def keyframe_error_max_deg(self) -> float:
        return float(np.degrees(self.keyframe_error.max()))


def curve_through(
    frames_key: np.ndarray, values: np.ndarray, frames_out: np.ndarray, smooth: bool
) -> np.ndarray:
    """Values (K, r) at keyframes, interpolated to (T, r) at ``frames_out``.

    Straight lines, or a not-a-knot cubic spline with ``smooth`` (both linear in the
    data). Outside the keyframes' span the nearest keyframe's values are held.
    """
    v = np.asarray(values, dtype=np.float64)
    f = np.clip(np.asarray(frames_out, dtype=np.float64), frames_key[0], frames_key[-1])
    if len(frames_key) == 1:
        return np.broadcast_to(v[0], (len(f), v.shape[1])).copy()
    if smooth:
        return CubicSpline(frames_key, v, axis=0)(f)
    # np.interp per column; the segment index is shared by all columns
    k = np.clip(np.searchsorted(frames_key, f, side="right") - 1, 0, len(frames_key) - 2)
    u = (f - frames_key[k]) / (frames_key[k + 1] - frames_key[k])
    return v[k] * (1.0 - u)[:, None] + v[k + 1] * u[:, None]


def root_path(
    poses: PoseSet,
    frames_out: np.ndarray,
    smooth: bool,
    default_height_m: float,
    frames_key: np.ndarray | None = None,
) -> np.ndarray:
    """(T, 37) poses with the root interpolated between keyframes that give one.

    Hinges are zero; see the module docstring for the rule. ``frames_key`` (K,) places
    the keyframes on the output's frame axis (default: their own frame numbers).
    """
    q = np.zeros((len(frames_out), NQ))
    has = np.flatnonzero(poses.has_root)
    if len(has) == 0:
        q[:, 2] = default_height_m
        q[:, 3] = 1.0
        return q
    fk = (poses.frames if frames_key is None else frames_key)[has].astype(np.float64)
    q[:, ROOT_POS] = curve_through(
        fk, poses.qpos[has, ROOT_POS], frames_out, smooth and len(has) >= 3
    )
    if len(has) == 1:
        q[:, ROOT_QUAT] = poses.qpos[has[0], ROOT_QUAT]
    else:
        rots = Rotation.from_quat(poses.qpos[has, ROOT_QUAT], scalar_first=True)
        f = np.clip(np.asarray(frames_out, dtype=np.float64), fk[0], fk[-1])
        q[:, ROOT_QUAT] = Slerp(fk, rots)(f).as_quat(scalar_first=True)
    return q


def interpolate(
    poses: PoseSet,
    ica: MotionICA | None = None,
    *,
    mode: str = "subspace",
    smooth: bool = False,
    fps: float | None = None,
    body: BodyParams | None = None,
    priors: tuple[ComponentPrior, ...] | None = None,
) -> Interpolation:
    """Interpolate a storyboard.

    Args:
        poses: the storyboard (keyframe poses at frame numbers).
        ica: the components (not needed for ``joint``).
        mode: ``subspace``, ``exact``, ``learned`` or ``joint``.
        smooth: splines instead of straight lines (the residual of ``learned`` too).
        fps: frame rate of the result; default the storyboard's, else the ICA's, else 30.
            With the storyboard's own ``fps`` given, its frame numbers are retimed to this
            rate (keyframes then fall on the nearest frame).
        body: the body of the result; default the ICA's.
        priors: for ``learned``, priors from :func:`ica.priors.fit_priors` (fitted here
            when None).

    Raises:
        InputError: for an unknown mode, a missing ICA, or keyframes without the root
            that the ICA's signals need.
    """
    if mode not in MODES:
        raise InputError(f"unknown interpolation mode {mode!r}; use one of {', '.join(MODES)}")
    if ica is None and mode != "joint":
        raise InputError(f"mode {mode} needs an ICA")
    if ica is not None:
        ica.require_motion_signals()
    spec = ica.spec if ica is not None else SignalSpec()
    if spec.has_root and not poses.has_root.all():
        k = int(np.argmin(poses.has_root))
        raise InputError(
            f"the ICA's signals include the root, but the pose at frame {int(poses.frames[k])} "
            "gives no root_position_m"
        )
    fps = fps or poses.fps or (ica.fps if ica is not None else None) or _DEFAULT_FPS
    body = body or (ica.body if ica is not None else None) or BodyParams()
    height = (ica.mean_root_height_m if ica is not None else None) or _DEFAULT_HEIGHT_M
    # keyframe numbers count frames at the storyboard's rate; the result is at ``fps``
    fk = poses.frames * (fps / poses.fps if poses.fps else 1.0)
    at = np.round(fk).astype(np.int64)
    if len(at) > 1 and np.any(np.diff(at) == 0):
        raise InputError(f"at {fps:g} fps two keyframes fall on one frame; use a higher --fps")
    check_motion_frames(float(at[-1]) + 1, f"the motion of this storyboard at {fps:g} fps")
    frames_out = np.arange(int(at[-1]) + 1)
    base = root_path(poses, frames_out, smooth, height, fk)
    theta_key = qpos_to_signals(poses.qpos, spec)

    y = None
    betas = None
    if mode == "joint":
        theta = curve_through(fk, theta_key, frames_out, smooth)
    else:
        assert ica is not None
        y_key = ica.transform(theta_key)
        r_key = ica.residual(theta_key)
        if mode == "learned":
            y, betas = _learned(ica, fk, y_key, frames_out, fps, priors)
        else:
            y = curve_through(fk, y_key, frames_out, smooth)
        theta = ica.inverse_transform(y)
        if mode != "subspace":
            theta = theta + curve_through(fk, r_key, frames_out, smooth)
    err = theta[at] - theta_key
    motion = Motion.from_qpos(signals_to_qpos(theta, base, spec), fps, body)
    return Interpolation(
        motion=motion, mode=mode, smooth=smooth,
        keyframe_error=np.sqrt((err**2).mean(axis=1)), components=y, betas=betas,
    )  # fmt: skip


def _learned(
    ica: MotionICA,
    fk: np.ndarray,
    y_key: np.ndarray,
    frames_out: np.ndarray,
    fps: float,
    priors: tuple[ComponentPrior, ...] | None,
) -> tuple[np.ndarray, tuple[float, ...]]:
    """Component curves (T, m) by the learned priors, and the Wiener rates chosen."""
    if len(ica.train_signals) == 0:
        raise InputError("the ICA keeps no training signals, so mode learned has no prior to learn")
    priors = priors or fit_priors(ica)
    train_fps = ica.fps or fps
    y_train = ica.transform(ica.train_signals)
    bounds = np.concatenate([[0], np.cumsum(ica.train_lengths)])
    gap_frames = float(np.median(np.diff(fk))) if len(fk) > 1 else 1.0
    gap_train = max(1, round(gap_frames * train_fps / fps))
    t_key = fk / fps
    t_out = np.clip(frames_out.astype(np.float64), fk[0], fk[-1]) / fps
    y = np.empty((len(frames_out), ica.n_components))
    betas = []
    for i, prior in enumerate(priors):
        curves = [y_train[a:b, i] for a, b in itertools.pairwise(bounds)]
        beta = choose_beta(curves, train_fps, gap_train, prior)
        y[:, i] = condition(t_key, y_key[:, i], t_out, prior, beta)
        betas.append(beta)
    return y, tuple(betas)
