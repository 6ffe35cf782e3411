"""Several people, one motion (【0023】): shared structure against individual style.

Fit one ICA on the motions together (:meth:`MotionICA.fit` with a list, one common mean),
then split each component's variance over all frames into the part between the motions
and the part within them (the law of total variance, frames weighted equally):

    var(y_i) = sum_k w_k (mean_k y_i - mean y_i)^2  +  sum_k w_k var_k(y_i),  w_k = T_k / T

A component whose variance lies mostly between the motions carries what differs from
one person to the next (posture, a constant lean, an arm held higher); one whose variance
lies within them is movement every motion makes.

With ``align_frames``, each motion's curve is also resampled to a common normalised time
(the motions are taken as one cycle or one performance each, start to end), and the
variance is split into that of the curve all motions share (the mean over motions at
each normalised time) and that of each motion's deviation from it: the share of a
component's time course that is common to everyone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from bodymodel.errors import InputError
from bodymodel.motion import Motion
from ica.model import MotionICA


@dataclass(frozen=True)
class GroupVariance:
    """Per component, how its variance splits over several motions.

    Attributes:
        between: (m,) variance of the per-motion means (component units^2).
        within: (m,) frame-weighted mean of the per-motion variances.
        shared_curve: (m,) variance of the mean time-normalised curve, or None.
        individual_curve: (m,) mean variance of each motion's deviation from it, or None.
    """

    between: np.ndarray = field(repr=False)
    within: np.ndarray = field(repr=False)
    shared_curve: np.ndarray | None = field(default=None, repr=False)
    individual_curve: np.ndarray | None = field(default=None, repr=False)

    @property
    def between_share(self) -> np.ndarray:
        """(m,) between / (between + within)."""
        return self.between / (self.between + self.within)

    @property
    def shared_share(self) -> np.ndarray | None:
        """(m,) shared / (shared + individual) of the time-normalised curves."""
        if self.shared_curve is None or self.individual_curve is None:
            return None
        return self.shared_curve / (self.shared_curve + self.individual_curve)


def group_variance(
    ica: MotionICA, motions: Sequence[Motion], align_frames: int | None = None
) -> GroupVariance:
    """Split each component's variance between and within the motions.

    Args:
        ica: components, usually fitted on ``motions`` together.
        motions: two or more motions on the ICA's body.
        align_frames: resample every curve to this many normalised-time samples for the
            shared/individual split; None to skip it.

    Raises:
        InputError: for fewer than two motions or a motion on another body.
    """
    if len(motions) < 2:
        raise InputError("the between/within split needs at least two motions")
    curves = [ica.transform(mo) for mo in motions]
    n = np.array([len(c) for c in curves], dtype=np.float64)
    w = n / n.sum()
    means = np.array([c.mean(axis=0) for c in curves])  # (k, m)
    grand = w @ means
    between = w @ (means - grand) ** 2
    within = w @ np.array([c.var(axis=0) for c in curves])
    shared = indiv = None
    if align_frames is not None:
        if align_frames < 2:
            raise InputError(f"align_frames must be at least 2, got {align_frames}")
        u = np.linspace(0.0, 1.0, align_frames)
        res = np.array(
            [
                np.column_stack(
                    [
                        np.interp(u, np.linspace(0.0, 1.0, len(c)), c[:, i])
                        for i in range(c.shape[1])
                    ]
                )
                for c in curves
            ]
        )  # (k, S, m)
        common = res.mean(axis=0)  # (S, m)
        shared = common.var(axis=0)
        indiv = ((res - common) ** 2).mean(axis=(0, 1))
    return GroupVariance(between, within, shared, indiv)
