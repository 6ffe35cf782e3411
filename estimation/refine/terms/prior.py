"""The sensitivity-weighted prior towards the spline, per degree of freedom.

The prior holds what the image does not see (docs/method.md, "Terms the patent does not have"): a
probe measures the luminance term's stiffness ``H_d`` for a uniform shift of each
channel (``PROBE``: 1 degree for an angle, 1 cm for a root position); a DOF below 5 %
of the best-seen one of its kind is held with ``prior * H_max``, one above 25 % is free,
and a small floor keeps the problem well posed. Hinges with a small anatomical range (at
most ``narrow_range_deg`` wide) are held whatever the image says (those at most
``held_range_deg`` wide do not reach here: the link's problem leaves them out of the
solve, so they keep their spline). With ``free_keys`` the
keyframe values get a prior of ``key_sigma_deg`` too (cm for root positions); a
keyframe the file trusts less than fully (its ``weight`` below 1, as ``hitogata
keyframes`` writes for poses fitted to landmarks) is free whatever ``free_keys`` says,
with ``key_sigma_deg / weight``.

The weights multiply ``x - xs``, the (nr * nch,) control values' change from the spline,
in the link's residual vector (row-major: control row, then channel).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from bodymodel.ranges import joint_range_deg
from bodymodel.skeleton import DOF_NAMES
from estimation.refine.settings import EstimateSettings

PROBE = {"angle": np.deg2rad(1.0), "position": 0.01}
"""The shift each kind of channel is probed with (rad for an angle, m for a root position)."""


class PriorWeights(NamedTuple):
    """The prior's residual weights and what they were derived from.

    Attributes:
        weights: (nr * nch,) residual weights of ``x - xs``.
        stiffness: (nch,) the luminance term's stiffness per channel (its squared change
            per squared probe, per rad^2 or m^2).
        narrow: (nch,) 1.0 where the hinge's anatomical range is narrow, else 0.0.
    """

    weights: np.ndarray
    stiffness: np.ndarray
    narrow: np.ndarray


def prior_weights(
    settings: EstimateSettings,
    link: int,
    ch: np.ndarray,
    rows: np.ndarray,
    key: np.ndarray,
    x0: np.ndarray,
    luminance: Callable[[np.ndarray], np.ndarray],
    key_weight: np.ndarray | None = None,
    moving: np.ndarray | None = None,
) -> PriorWeights:
    """Prior residual weights: stiff where the image is not.

    Args:
        settings: estimation settings (``prior``, ``beta``, ``narrow_range_deg``,
            ``free_keys``, ``key_sigma_deg``).
        link: index into ``LINK_NAMES`` (0, the root, has three position channels).
        ch: (nch,) the DOF indices of the link's channels.
        rows: (nr,) the control rows that move.
        key: (n+1,) bool, whether knot i carries a keyframe value.
        x0: (nr * nch,) the control values of all nch channels at the start, where the
            probes are taken.
        luminance: the luminance residuals at (nr * nch,) control values.
        key_weight: (n+1,) the trust in knot i's keyframe value (1 where none is less
            than fully trusted; None: all 1). Knots below 1 are free, held with
            ``key_sigma_deg / weight``.
        moving: (nmv,) the channels the solve moves (indices into ``ch``; None: all).
            Every channel is probed, so the best-seen one (the reference of the gates)
            may be a held one; the weights are those of the moving channels.

    Returns:
        The weights (nr * nmv,), and the stiffness and the narrow-range flags of the
        moving channels.
    """
    nr, nch = len(rows), len(ch)
    mv = np.arange(nch) if moving is None else np.asarray(moving)
    lum0 = luminance(x0)
    kinds = ["position" if (link == 0 and c < 3) else "angle" for c in range(nch)]
    spans = np.array([np.ptp(joint_range_deg(DOF_NAMES[d])) if d >= 6 else 360.0 for d in ch])
    narrow = (spans <= settings.narrow_range_deg).astype(float)
    stiff = np.zeros(nch)
    for c in range(nch):
        delta = PROBE[kinds[c]]
        x = x0.reshape(nr, nch).copy()
        x[:, c] += delta
        d = luminance(x.ravel()) - lum0
        stiff[c] = float(d @ d) / delta**2
    w = np.zeros(nch)
    for kind in set(kinds):
        cols = np.array([k == kind for k in kinds])
        h_max = stiff[cols].max()
        # only what the image barely sees is held (a quadratic pull would fight the
        # large corrections a swing needs): full weight below 5 % of the best-seen
        # DOF's stiffness, none above 25 %
        ratio = stiff[cols] / max(h_max, 1e-30)
        gate = np.clip((0.25 - ratio) / 0.2, 0.0, 1.0)
        if kind == "angle" and link != 0:
            # hinges with a small anatomical range (a knee's or an elbow's sideways
            # tilt, +-15 degrees) are held too: fitted freely they drift to mimic
            # the large hinges of the same joint
            gate = np.maximum(gate, narrow[cols])
        floor = 1e-3 * settings.beta / PROBE[kind] ** 2 / 25.0
        w[cols] = settings.prior * h_max * gate + floor
    w, stiff, narrow, kinds = w[mv], stiff[mv], narrow[mv], [kinds[c] for c in mv]
    nch = len(mv)
    per_param = np.sqrt(np.tile(w / nr, nr))
    kw = np.ones(len(key)) if key_weight is None else np.asarray(key_weight, dtype=np.float64)
    if settings.free_keys or (kw < 1.0).any():
        key_row = (rows % 3 == 0) & np.asarray(key)[rows // 3]
        is_key = key_row[:, None].repeat(nch, 1).ravel()
        sigma = np.array([0.01 * settings.key_sigma_deg if k == "position" else np.deg2rad(settings.key_sigma_deg)
                          for k in kinds])  # fmt: skip
        trust = np.repeat(kw[rows // 3], nch)  # per parameter: its knot's trust
        key_w = np.tile(np.sqrt(settings.beta / nr) / sigma, nr) * trust
        per_param = np.where(is_key, np.maximum(per_param, key_w), per_param)
    return PriorWeights(per_param, stiff, narrow)


class PriorTerm:
    """The prior's rows: ``weights * (x - xs)``, the control values' change from the spline.

    Args:
        weights: (nr * nmv,) from :func:`prior_weights`.
        xs: (nr * nmv,) the spline's control values (the initial estimate).
    """

    name = "prior"

    def __init__(self, weights: np.ndarray, xs: np.ndarray) -> None:
        self.weights, self.xs = weights, xs

    def residuals(self, x: np.ndarray) -> np.ndarray:
        return self.weights * (x - self.xs)

    def value(self, x: np.ndarray) -> float:
        r = self.residuals(x)
        return float(r @ r)

    def jacobian(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """``(rows, cols, vals, n_rows)``: the diagonal."""
        n = len(self.xs)
        return np.arange(n), np.arange(n), self.weights, n


class DepthPrior:
    """The root's motion along the optical axis tied to the spline's (one camera does not
    see depth): one row per control row, ``depth_prior`` for a 2 cm mean drift.

    Args:
        weight: ``EstimateSettings.depth_prior``.
        axis: (3,) the camera's optical axis in the world.
        xs: (nr * nmv,) the spline's control values; the first three of each row are
            the root's position (m).
        nmv: the moving channels per control row.
    """

    def __init__(self, weight: float, axis: np.ndarray, xs: np.ndarray, nmv: int) -> None:
        self.axis, self.xs, self.nmv = axis, xs, nmv
        self.nr = len(xs) // nmv
        self.weight = float(np.sqrt(weight / self.nr) / 0.02)

    def residuals(self, x: np.ndarray) -> np.ndarray:
        dx = (x - self.xs).reshape(self.nr, self.nmv)[:, 0:3]
        return self.weight * (dx @ self.axis)

    def jacobian(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """``(rows, cols, vals, n_rows)``."""
        nr = self.nr
        rows = np.repeat(np.arange(nr), 3)
        cols = (np.arange(nr)[:, None] * self.nmv + np.arange(3)).ravel()
        return rows, cols, np.tile(self.weight * self.axis, nr), nr
