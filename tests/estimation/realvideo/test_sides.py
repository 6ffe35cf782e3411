"""Left/right swaps of a pose model undone by their motion."""

from __future__ import annotations

import numpy as np

from estimation.realvideo.sides import BODY_PAIRS, GROUPS, consistent_sides, heading_states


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


def _turner(n: int, degrees_per_frame: float) -> np.ndarray:
    """(n, 33, 3) 3D landmarks (camera axes, y down) of a person turning about the
    vertical at a steady rate: every left landmark 0.15 m to the person's left."""
    yaw = np.radians(degrees_per_frame) * np.arange(n)
    left = np.stack([np.cos(yaw), np.zeros(n), np.sin(yaw)], 1)
    w = np.full((n, 33, 3), np.nan)
    for a, b in BODY_PAIRS:
        height = np.array([0.0, -0.5 if a < 23 else 0.0, 0.0])
        w[:, a] = height + 0.15 * left
        w[:, b] = height - 0.15 * left
    return w


def test_a_front_back_mistake_is_undone_by_the_turn_of_the_3d_landmarks() -> None:
    """A pose model that names every landmark with the other side's name for frames
    20-39 (2D and 3D alike): the 2D landmarks overlap (side-on, no jump) but the 3D
    facing flips by 180 degrees; the whole-body pass swaps exactly those frames back."""
    truth3 = _turner(60, 2.0)
    seen3 = truth3.copy()
    idx = [i for p in BODY_PAIRS for i in p]
    flip = [i for a, b in BODY_PAIRS for i in (b, a)]
    bad = np.zeros(60, bool)
    bad[20:40] = True
    seen3[np.ix_(bad, idx)] = truth3[np.ix_(bad, flip)]
    lm2 = np.zeros((60, 33, 2))  # a side view: left and right at the same pixels
    _, (world,), swapped = consistent_sides(lm2, seen3, world=seen3)
    assert np.array_equal(swapped["body"], bad)
    np.testing.assert_allclose(world, truth3)
    # without the 3D landmarks, nothing in 2D tells
    _, _, swapped2 = consistent_sides(lm2, seen3)
    assert "body" not in swapped2 and not swapped2["arms"].any()


def test_a_real_turn_is_not_a_swap() -> None:
    """Two whole turns at 12 degrees a frame (a 720-degree spin in two seconds at 30
    fps): the facing turns smoothly, so nothing is swapped."""
    w = _turner(60, 12.0)
    assert not heading_states(w, 0.05).any()
