"""Editing a motion through its component curves (【0019】, 【0021】) and isolating one (Fig. 4).

Component numbers are 1-based, as in the patent's figures and on the command line.
Component curves have unit variance over the motions fitted, so a gain of 2 doubles a
component's swing, and an offset of 1 moves it by one standard deviation.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from bodymodel.errors import InputError
from bodymodel.motion import Motion
from ica.model import MotionICA


def smooth_window(n_frames: int, start: int, stop: int, ramp: int = 0) -> np.ndarray:
    """(T,) weight 1 on frames ``start``..``stop - 1``, 0 outside, raised-cosine ramps.

    Args:
        n_frames: T.
        start, stop: the window (frames, stop exclusive).
        ramp: frames over which the weight rises before ``start`` and falls after
            ``stop - 1`` (0: a hard window).
    """
    if not 0 <= start < stop:
        raise InputError(f"a frame window needs 0 <= start < stop, got {start}:{stop}")
    if ramp < 0:
        raise InputError(f"a ramp must be >= 0 frames, got {ramp}")
    f = np.arange(n_frames, dtype=np.float64)
    w = ((f >= start) & (f < stop)).astype(np.float64)
    if ramp > 0:
        # distance outside the window, in ramps; 0.5 (1 + cos pi d) has zero slope at
        # both ends, so the edited curve keeps a continuous velocity
        d = np.maximum(start - f, f - (stop - 1)) / (ramp + 1)
        inside = (d > 0) & (d < 1)
        w[inside] = 0.5 * (1.0 + np.cos(np.pi * d[inside]))
    return w


@dataclass(frozen=True)
class Gain:
    """Scale a component's curve (about the fit's mean, where it is 0).

    Attributes:
        component: 1-based component number.
        gain: the factor.
        start, stop: an optional frame window (stop exclusive); None: the whole motion.
        ramp: frames of smooth ramp on each side of the window.
    """

    component: int
    gain: float
    start: int | None = None
    stop: int | None = None
    ramp: int = 0

    def weight(self, n_frames: int) -> np.ndarray:
        if self.start is None and self.stop is None:
            return np.ones(n_frames)
        start = 0 if self.start is None else self.start
        stop = n_frames if self.stop is None else self.stop
        return smooth_window(n_frames, start, stop, self.ramp)

    def apply(self, y: np.ndarray, col: int) -> None:
        """Edit column ``col`` of the (T, m) curves in place."""
        # the gain blends in with the window's weight: 1 outside, ``gain`` inside
        g = 1.0 + (self.gain - 1.0) * self.weight(len(y))
        y[:, col] *= g


@dataclass(frozen=True)
class Offset:
    """Add a constant to a component's curve (in its standard deviations)."""

    component: int
    offset: float

    def apply(self, y: np.ndarray, col: int) -> None:
        """Edit column ``col`` of the (T, m) curves in place."""
        y[:, col] += self.offset


@dataclass(frozen=True)
class Replace:
    """Replace a component's curve by another (T,) curve."""

    component: int
    curve: np.ndarray = field(repr=False)

    def apply(self, y: np.ndarray, col: int) -> None:
        """Edit column ``col`` of the (T, m) curves in place."""
        c = np.asarray(self.curve, dtype=np.float64)
        if c.shape != (len(y),):
            raise InputError(
                f"a replacement curve for component {self.component} must have {len(y)} values, got {c.shape}"
            )
        if not np.isfinite(c).all():
            raise InputError(
                f"the replacement curve for component {self.component} has a non-finite value"
            )
        y[:, col] = c


Edit = Gain | Offset | Replace


def edit_curves(ica: MotionICA, y: np.ndarray, edits: Sequence[Edit]) -> np.ndarray:
    """(T, m) component curves with the edits applied in order.

    Raises:
        InputError: for a component number out of range or a bad window.
    """
    out = np.array(y, dtype=np.float64, copy=True)
    for e in edits:
        e.apply(out, ica.component_index(e.component))
    return out


def edit_motion(
    ica: MotionICA, motion: Motion, edits: Sequence[Edit], keep_residual: bool = True
) -> Motion:
    """The motion with edited component curves, on the same body.

    With ``keep_residual`` (default) what the components do not hold is carried over,
    so that no edits give the motion back exactly; without it the result lies in the
    components' subspace.
    """
    y = ica.transform(motion)
    r = ica.residual(motion) if keep_residual else None
    return ica.to_motion(ica.inverse_transform(edit_curves(ica, y, edits), r), motion)


def isolate_curves(ica: MotionICA, y: np.ndarray, component: int) -> np.ndarray:
    """(T, m) curves with every component but one held at its mean over the motion."""
    i = ica.component_index(component)
    out = np.broadcast_to(y.mean(axis=0), y.shape).copy()
    out[:, i] = y[:, i]
    return out


def isolate(ica: MotionICA, motion: Motion, component: int) -> Motion:
    """The basic motion of one component (Fig. 4): the others at their mean, no residual.

    The sum over all components of the isolated motions' signals, minus (m - 1) times
    the mean motion's (A mean(y) + C), is the motion's reconstruction A y + C.
    """
    y = ica.transform(motion)
    return ica.to_motion(ica.inverse_transform(isolate_curves(ica, y, component)), motion)
