"""The cover term: the silhouette's pixels a link should cover, and what they cost."""

from __future__ import annotations

import numpy as np

from bodymodel.body import get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import DOF_NAMES, LINK_NAMES
from estimation.refine import EstimateSettings
from estimation.refine.link_problem import LinkProblem
from estimation.refine.splines import MotionSpline
from estimation.refine.terms.cover import (
    CoverTargets,
    cover_residuals,
    cover_targets,
    nearest_sample_px,
    sample_gap_px,
)
from estimation.refine.video_terms import VideoTerms
from estimation.synthetic.synth import synthetic_walk


def _scene() -> tuple[np.ndarray, np.ndarray]:
    """One 40x60 frame: link 0 rendered at columns 5-14, link 1 at 30-34; the person's
    silhouette is both and columns 35-44 beside link 1 (which the render misses)."""
    mask = np.full((1, 40, 60), -1, np.int16)
    mask[0, 10:30, 5:15] = 0
    mask[0, 10:30, 30:35] = 1
    fg = np.zeros((1, 40, 60), bool)
    fg[0, 10:30, 5:15] = True
    fg[0, 10:30, 30:45] = True
    return fg, mask


def test_the_pixels_near_a_link_that_no_other_covers() -> None:
    fg, mask = _scene()
    rng = np.random.default_rng(0)
    t1 = cover_targets(fg, mask, [1], reach_px=15.0, per_frame=1000, rng=rng)
    sel = t1.weight[0] > 0
    u = t1.pixels[0, sel, 0]
    assert t1.total == 20 * 15  # its own 5 columns and the 10 beside it
    assert u.min() == 30 and u.max() == 44
    assert t1.covered[0][sel].sum() == 20 * 5
    # the distance to link 0's pixels (columns 5-14) of each
    assert np.allclose(t1.others_px[0, sel], u - 14, atol=0.5)
    # link 0 leaves no pixel near it uncovered, and link 1's are out of its reach
    t0 = cover_targets(fg, mask, [0], reach_px=15.0, per_frame=1000, rng=rng)
    assert t0.total == 20 * 10
    near = cover_targets(fg, mask, [1], reach_px=4.0, per_frame=1000, rng=rng)
    assert near.total == 20 * (5 + 4)


def test_a_draw_stands_for_the_whole_frame() -> None:
    fg, mask = _scene()
    t = cover_targets(fg, mask, [1], reach_px=15.0, per_frame=50, rng=np.random.default_rng(1))
    assert np.count_nonzero(t.weight) == 50
    assert np.isclose(t.total, 20 * 15)


def test_residuals_are_distance_beyond_the_sample_gap() -> None:
    # samples on a 2-pixel grid over columns 30-34
    uu, vv = np.meshgrid(np.arange(30, 35, 2.0), np.arange(10, 30, 2.0))
    uv = np.stack([uu.ravel(), vv.ravel()], -1)[None]
    pix = np.array([[[31.0, 11.0], [40.0, 20.0], [60.0, 20.0]]])
    t = CoverTargets(pix, np.ones((1, 3)), np.array([[True, False, False]]),
                     np.array([[np.inf, np.inf, 3.0]]))
    d = nearest_sample_px(uv, pix)[0]
    assert np.allclose(d, [np.sqrt(2), 6.0, 26.0])
    gap = sample_gap_px(uv, t)
    assert np.isclose(gap, np.sqrt(2))
    r = cover_residuals(uv, t, gap, cap_px=5.0)[0]
    # the third is nearer another link's pixels (3 px) than this link's samples
    assert np.allclose(r, [0.0, (6.0 - np.sqrt(2)) / 5.0, 3.0 / 5.0])


def test_a_forearm_folded_inside_the_silhouette_pays_for_the_pixels_it_misses() -> None:
    """The truth lets the left arm hang straight; the estimate folds the forearm up
    onto the upper arm, inside the person's silhouette from this view. The silhouette
    term hardly sees it; the cover term, far higher than at the truth, does."""
    body = get_body()
    truth = np.asarray(synthetic_walk(6).qpos).copy()
    truth[:, DOF_NAMES.index("shoulder_l_x") + 1] = 0.0
    truth[:, DOF_NAMES.index("elbow_l_y") + 1] = 0.0
    wrong = truth.copy()
    wrong[:, DOF_NAMES.index("elbow_l_y") + 1] = np.deg2rad(-150.0)
    cam = Camera.orbit(180, 5, 3.0, (truth[0, 0], truth[0, 1], 1.0), 160, 120)
    keys = np.array([0, 5])
    s = EstimateSettings(max_samples=300, cover=1.0)
    link = LINK_NAMES.index("forearm_l")
    with BodyRenderer(body, cam, fast=True) as r:
        masks = np.stack([r.depth_and_mask(q)[1] for q in truth])
        frames = np.zeros(masks.shape, np.float32)
        terms = VideoTerms(body, cam, frames, s, r, person_masks=masks >= 0)
        out = {}
        for name, q in (("truth", truth), ("wrong", wrong)):
            ms = MotionSpline.from_keyframes(np.arange(6), q).subdivide_every(s.knot_step)
            terms.cache.update(q)
            prob = LinkProblem(terms, s, ms, ms, link, keys, 30.0)
            out[name] = prob.data_terms(prob.channel_values(prob.x0))
    assert out["wrong"]["cover"] > 20 * max(out["truth"]["cover"], 1e-4), out
    assert out["wrong"]["cover"] > 10 * out["wrong"]["silhouette"], out
