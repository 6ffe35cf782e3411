"""Several people, one motion: variance between and within motions per component."""

from __future__ import annotations

import numpy as np
import pytest

from bodymodel.errors import InputError
from ica.groups import group_variance
from ica.model import MotionICA


def test_between_within_split(make_walk) -> None:
    # three "people": the same walk with different posture (style) and noise
    people = [make_walk(200, seed=5, style=0.25 * k) for k in range(3)]
    ica = MotionICA.fit(people, variance=0.95)
    g = group_variance(ica, people, align_frames=100)
    # total variance over the stacked frames is 1 per component (unit variance)
    np.testing.assert_allclose(g.between + g.within, 1.0, atol=1e-9)
    # brute force: the variance of the per-motion means, weighted by frames
    y = [ica.transform(p) for p in people]
    n = np.array([len(c) for c in y])
    means = np.array([c.mean(0) for c in y])
    np.testing.assert_allclose(g.between, (n[:, None] * means**2).sum(0) / n.sum(), atol=1e-12)
    # one component carries the posture difference almost entirely, the rest move
    share = g.between_share
    assert share.max() > 0.9 and np.sort(share)[-2] < 0.1
    # the people differ only in posture, so the time-normalised curves of the moving
    # components are almost all shared
    moving = share < 0.1
    assert np.all(g.shared_share[moving] > 0.9)
    with pytest.raises(InputError, match="at least two"):
        group_variance(ica, people[:1])
