"""The sensitivity-weighted prior: its gates against a luminance of known stiffness."""

from __future__ import annotations

import numpy as np

from bodymodel.dynamics.inverse import LINK_DOFS
from bodymodel.skeleton import LINK_NAMES
from estimation.refine.settings import EstimateSettings
from estimation.refine.terms.prior import PROBE, prior_weights

LINK = LINK_NAMES.index("thigh_l")  # hip_l x, y, z: ranges 75, 155, 90 deg, none narrow
CH = np.arange(LINK_DOFS[LINK].start, LINK_DOFS[LINK].stop)
NR = 4


def _luminance(stiff: np.ndarray):
    """Residuals sqrt(s_c) x[r, c]: a uniform shift of channel c by d costs s_c NR d^2."""

    def f(x: np.ndarray) -> np.ndarray:
        return (np.sqrt(stiff)[None, :] * x.reshape(NR, len(stiff))).ravel()

    return f


def _weights(stiff: np.ndarray, moving: np.ndarray | None = None) -> np.ndarray:
    s = EstimateSettings()
    x0 = np.zeros(NR * len(stiff))
    pw = prior_weights(s, LINK, CH, np.arange(1, NR + 1), np.zeros(3, bool), x0,
                       _luminance(stiff), moving=moving)  # fmt: skip
    return pw.weights.reshape(NR, -1)[0] ** 2 * NR  # per channel: w_c


def test_only_what_the_image_barely_sees_is_held() -> None:
    s = EstimateSettings()
    stiff = np.array([1.0, 100.0, 3.0])  # 1 % and 3 % of the best-seen: held; it: free
    w = _weights(stiff)
    h_max = 100.0 * NR  # the probe's squared change per squared probe
    floor = 1e-3 * s.beta / PROBE["angle"] ** 2 / 25.0
    assert np.allclose(w, [s.prior * h_max + floor, floor, s.prior * h_max + floor])
    # between 5 % and 25 % of the best-seen the weight falls linearly: 15 % is half
    w = _weights(np.array([15.0, 100.0, 30.0]))
    assert np.allclose(w, [0.5 * s.prior * h_max + floor, floor, floor])


def test_a_held_channel_still_sets_the_reference() -> None:
    # the best-seen channel (y) is held out of the solve: the others' weights are what
    # they are with it in, and only theirs come back
    stiff = np.array([1.0, 100.0, 3.0])
    full = _weights(stiff)
    kept = _weights(stiff, moving=np.array([0, 2]))
    assert kept.shape == (2,)
    assert np.allclose(kept, full[[0, 2]])
    # had the reference been the moving channels' own best (z, 3), x would sit at 33 %
    # of it, above the 25 % where the prior lets go: at the floor, free
    floor = 1e-3 * EstimateSettings().beta / PROBE["angle"] ** 2 / 25.0
    assert kept[0] > 1000 * floor
