"""Left/right swaps of a pose model undone by their motion."""

from __future__ import annotations

import numpy as np

from estimation.sides import GROUPS, consistent_sides


def _walker(n: int = 40) -> np.ndarray:
    """(n, 33, 2) a side view of a walker: the legs scissor, the arms swing against them."""
    t = np.arange(n)
    lm = np.full((n, 33, 2), np.nan)
    swing = 25 * np.sin(2 * np.pi * t / 30)
    x0 = 100 + 2.0 * t
    for i, (side, sign) in enumerate(((0, 1.0), (1, -1.0))):
        lm[:, 11 + side] = np.stack([x0 + 3 * i, np.full(n, 100.0)], 1)
        lm[:, 13 + side] = np.stack([x0 - sign * 0.5 * swing, np.full(n, 130.0)], 1)
        lm[:, 15 + side] = np.stack([x0 - sign * swing, np.full(n, 160.0)], 1)
        lm[:, 23 + side] = np.stack([x0 + 3 * i, np.full(n, 160.0)], 1)
        lm[:, 25 + side] = np.stack([x0 + sign * 0.6 * swing, np.full(n, 205.0)], 1)
        lm[:, 27 + side] = np.stack([x0 + sign * swing, np.full(n, 250.0)], 1)
    return lm


def test_swapped_legs_are_swapped_back() -> None:
    truth = _walker()
    seen = truth.copy()
    legs = [i for p in GROUPS["legs"] for i in p]
    flip = [i for a, b in GROUPS["legs"] for i in (b, a)]
    bad = np.zeros(len(seen), bool)
    bad[[3, 4, 12, 13, 14, 27]] = True  # not where the legs cross (t = 0, 15, 30)
    seen[np.ix_(bad, legs)] = truth[np.ix_(bad, flip)]
    conf = np.tile(np.linspace(0, 1, 33), (len(seen), 1))
    conf_seen = conf.copy()
    conf_seen[np.ix_(bad, legs)] = conf[np.ix_(bad, flip)]
    fixed, (conf_fixed,), swapped = consistent_sides(seen, conf_seen)
    assert np.array_equal(swapped["legs"], bad)
    assert not swapped["arms"].any()
    np.testing.assert_array_equal(fixed, truth)
    np.testing.assert_array_equal(conf_fixed, conf)  # the confidences follow their landmarks


def test_a_clean_track_is_left_alone_and_gaps_do_not_matter() -> None:
    truth = _walker()
    truth[20:23] = np.nan  # the person lost for three frames
    fixed, _, swapped = consistent_sides(truth)
    assert not any(s.any() for s in swapped.values())
    np.testing.assert_array_equal(np.isnan(fixed), np.isnan(truth))
