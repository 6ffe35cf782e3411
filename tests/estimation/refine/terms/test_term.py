"""The terms' interface: residual blocks, and a link's objective as the sum of its terms."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from bodymodel.body import get_body
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import LINK_NAMES
from estimation.refine import EstimateSettings
from estimation.refine.link_problem import LinkProblem
from estimation.refine.splines import MotionSpline
from estimation.refine.terms.term import Block, per_frame_block
from estimation.refine.video_terms import VideoTerms


def test_a_block_row_is_its_weight_times_its_signed_sum() -> None:
    q = {"v": np.arange(12.0).reshape(3, 4)}
    fr, col = np.array([1, 2]), np.array([3, 0])
    b = Block("v", np.array([2.0, -1.0]), ((1.0, fr, col), (-1.0, fr - 1, col)))
    # row 0: 2 (v[1,3] - v[0,3]); row 1: -(v[2,0] - v[1,0])
    assert np.array_equal(b.raw(q), [2.0 * (7.0 - 3.0), -(8.0 - 4.0)])
    assert np.array_equal(b.frames, fr) and np.array_equal(b.columns, col) and len(b) == 2
    w = np.array([[1.0, 0.0, 2.0, 0.5], [0.0, 1.0, 1.0, 3.0], [1.0, 1.0, 1.0, 1.0]])
    p = per_frame_block("v", w)
    assert np.array_equal(p.raw(q), (w * q["v"]).ravel())
    assert np.array_equal(p.frames, np.repeat(np.arange(3), 4))


@pytest.mark.parametrize("link", ["pelvis", "thigh_l", "forearm_r"])
def test_the_objective_is_the_sum_of_its_terms(tiny_walk: Callable[[float], dict],
                                               link: str) -> None:  # fmt: skip
    """Per term, per frame and in the residual vector, the same objective: the residual
    vector's squares are the terms' values and the prior, and the per-frame costs add up
    to the data terms."""
    tiny = tiny_walk(2.0)
    body, cam, p = get_body(), tiny["camera"], tiny["poses"]
    s = EstimateSettings(max_samples=120)
    ms = MotionSpline.from_keyframes(p.frames, p.qpos).subdivide_every(s.knot_step)
    with BodyRenderer(body, cam, fast=True) as r:
        terms = VideoTerms(body, cam, tiny["frames"], s, r)
        terms.cache.update(ms.qpos(np.arange(len(tiny["frames"]))))
        prob = LinkProblem(terms, s, ms, ms, LINK_NAMES.index(link), p.frames, tiny["fps"])
        x = prob.x0 + 1e-3 * np.random.default_rng(0).normal(size=len(prob.x0))
        parts = prob.terms(x)
        r2 = prob.residuals(x)
        values = prob.channel_values(x)
        per_frame = prob.frame_costs_from_values(values)
        data = prob.data_terms(values)
    assert [t.name for t in prob.image_terms][:2] == ["luminance", "silhouette"]
    assert "torque" in parts and "prior" in parts
    depth = 0.0
    if prob.depth is not None:
        d = prob.depth.residuals(x)
        depth = float(d @ d)
    assert float(r2 @ r2) == pytest.approx(sum(parts.values()) + depth, rel=1e-12)
    assert per_frame.sum() == pytest.approx(sum(data.values()), rel=1e-12)
    # at the start the luminance term is beta and the torque term alpha
    start = prob.terms(prob.x0)
    assert start["luminance"] == pytest.approx(s.beta, rel=1e-9)
    assert start["torque"] == pytest.approx(s.alpha, rel=1e-9)
