"""The search's dynamic programming (Viterbi) against brute force over all paths."""

from __future__ import annotations

import itertools

import numpy as np

from estimation.refine.search import smooth_path


def _path_cost(costs, states, path, smooth):
    free = costs[:, 1:-1]
    u = costs / free[np.isfinite(free)].mean()
    total = sum(u[s, f] for f, s in enumerate(path))
    return total + smooth * sum((states[b] - states[a]) ** 2 for a, b in itertools.pairwise(path))


def test_smooth_path_is_the_cheapest_path():
    rng = np.random.default_rng(3)
    states = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
    fixed = np.array([True, False, False, False, False, True])
    for smooth in (0.0, 0.3, 2.0):
        costs = rng.random((len(states), len(fixed)))
        costs[0, 2] = np.inf  # not allowed there
        path = smooth_path(costs, states, fixed, smooth)
        assert path[0] == path[-1] == 2  # fixed frames stay at the zero state
        assert path[2] != 0
        best = min(
            (p for p in itertools.product(range(len(states)), repeat=len(fixed))
             if p[0] == 2 and p[-1] == 2 and p[2] != 0),
            key=lambda p: _path_cost(costs, states, p, smooth),
        )  # fmt: skip
        assert np.isclose(
            _path_cost(costs, states, path, smooth), _path_cost(costs, states, best, smooth)
        )


def test_smooth_path_follows_a_clear_minimum_and_smooths_an_outlier():
    states = np.arange(-6, 7, dtype=float)
    truth = np.array([0, 1, 2, 3, 4, 4, 3, 2, 1, 0])
    costs = (states[:, None] - truth[None, :]) ** 2 + 1.0
    costs[np.searchsorted(states, -5), 5] = 0.0  # one frame's spurious match
    fixed = np.zeros(len(truth), bool)
    fixed[[0, -1]] = True
    # costs count in units of their mean (about 20 here): a light smoothness
    path = states[smooth_path(costs, states, fixed, 0.01)]
    assert np.array_equal(path, truth)
