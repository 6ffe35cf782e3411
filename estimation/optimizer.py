"""The hierarchical optimiser (【0014】, eq. 15): level by level, link by link.

Starting from the Hermite spline through the keyframes (subdivided by de Casteljau so
that knots lie at most ``knot_step`` frames apart), each link's control values are
moved to minimise its objective while the lower levels stay fixed: level 0 (pelvis,
the six root channels), level 1 (torso, thighs), level 2 (head, upper arms, shanks),
level 3 (forearms).

- The pelvis is fitted from the trunk's surface (pelvis, torso, head): the limbs are
  still at the spline then and would drag it.
- Any other link is fitted from its own surface. Its children are still at the spline
  when it is solved (a shank can be 60 degrees off there), so their surfaces would drag
  it: on the walk benchmark (keyframes every 15, 3 deg noise) fitting from the subtree
  gave 3.83 deg against 3.43 from the link's own surface (``subtree`` and
  ``joint_children`` bring the older behaviour back).

Per link the objective is a sum of squared residuals (see :mod:`estimation.costs`):

- luminance (``beta``): per-sample intensity differences (``pixel``, against the
  bracketing keyframes by default) or differences of region means (``region``),
  weighted by each link's visible fraction, normalised by their value at the start;
- torque (``alpha``): the joint torques per frame (eq. 13), normalised likewise; zero
  in the ``luminance`` method, absent for the pelvis with ``fixed_base``;
- silhouette: samples that fall off the person's silhouette (the video minus its median
  frame) or out of the image pay their distance to it (capped at 5 pixels);
- prior towards the spline, per degree of freedom, weighted by how little the image
  constrains it (:mod:`estimation.prior`);
- root depth: the pelvis' motion along the optical axis (which one camera hardly sees)
  is tied to the spline's.

Each solve starts with a coarse search (:mod:`estimation.search`): shifts of the
flexion channel (of the root's position and rotation) are scored frame by frame, a
smooth path through the scores is found by dynamic programming (Viterbi), and the
spline is fitted to it. The local solve is then ``scipy``'s ``least_squares`` (default)
or ``nlopt``'s BOBYQA (:mod:`estimation.link_problem`); either way a link's result is
kept only if its objective is not above its start, so the optimiser never makes it
worse.

Depth and masks are rendered once per level (:class:`~estimation.occlusion.DepthCache`
re-renders only frames whose pose moved by more than ``move_px`` pixels); visibility is
fixed during one link's solve.

The modules, in the order they depend on each other: :mod:`estimation.settings`
(settings and result types) <- :mod:`estimation.prior`, :mod:`estimation.search`,
:mod:`estimation.video_terms` <- :mod:`estimation.link_problem` <- this driver, which
re-exports the names that used to live here.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from bodymodel.body import Body
from bodymodel.camera import Camera
from bodymodel.errors import InputError
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import LINK_NAMES, links_at_level
from estimation.link_problem import LinkProblem
from estimation.search import smooth_path
from estimation.settings import (
    METHODS,
    OPTIMIZERS,
    EstimateResult,
    EstimateSettings,
    LinkReport,
)
from estimation.splines import MotionSpline
from estimation.video_terms import VideoTerms

__all__ = [
    "METHODS",
    "OPTIMIZERS",
    "EstimateResult",
    "EstimateSettings",
    "LinkProblem",
    "LinkReport",
    "VideoTerms",
    "estimate_motion",
    "smooth_path",
]

os.environ.setdefault("MUJOCO_GL", "egl")


def estimate_motion(
    body: Body,
    camera: Camera,
    frames: np.ndarray,
    key_frames: np.ndarray,
    key_qpos: np.ndarray,
    fps: float,
    settings: EstimateSettings | None = None,
    progress: bool = False,
) -> EstimateResult:
    """Estimate the motion of every frame from a video and keyframes.

    Args:
        body: the subject's body.
        camera: the video's camera (its size must be the frames').
        frames: (F, H, W) float luminance of the frames to estimate.
        key_frames: (K,) keyframe numbers in 0 .. F-1, the first 0 and the last F-1.
        key_qpos: (K, 37) keyframe poses.
        fps: frame rate (frames/s).
        settings: how (defaults: the patent method, scipy).
        progress: print one line per level and link on stderr.

    Returns:
        The estimate, the spline it started from and per-link reports.
    """
    s = settings or EstimateSettings()
    start = time.perf_counter()
    n = len(frames)
    keys = np.asarray(key_frames, dtype=np.int64)
    if keys[0] != 0 or keys[-1] != n - 1:
        raise InputError("the first and the last estimated frame must be keyframes")
    ms0 = MotionSpline.from_keyframes(keys, key_qpos).subdivide_every(s.knot_step)
    all_frames = np.arange(n)
    spline_qpos = ms0.qpos(all_frames)
    reports: list[LinkReport] = []
    if s.method == "spline" or n < 3:
        return EstimateResult(spline_qpos, spline_qpos, reports, time.perf_counter() - start, 0, s)
    with BodyRenderer(body, camera, fast=True) as renderer:
        terms = VideoTerms(body, camera, frames, s, renderer)
        ms = ms0
        for p in range(s.passes):
            for level in range(4):
                terms.cache.update(ms.qpos(all_frames))
                for name in links_at_level(level):
                    t0 = time.perf_counter()
                    li = LINK_NAMES.index(name)
                    prob = LinkProblem(terms, s, ms, ms0, li, keys, fps)
                    before = prob.terms(prob.x0)
                    start_x, n_coarse = None, 0
                    if s.coarse_blur_px > 0:
                        # coarse to fine: a blurred image first widens the basin of
                        # attraction (a shank can be 10 pixels off the spline)
                        coarse = LinkProblem(terms, s, ms, ms0, li, keys, fps, coarse=True)
                        start_x, _, _, n_coarse = coarse.solve()
                    x, c0, c1, nfev = prob.solve(start_x)
                    nfev += n_coarse
                    ms = prob.updated(x)
                    rep = LinkReport(level, name, c0, c1, nfev, time.perf_counter() - t0, len(x),
                                     before, prob.terms(x))  # fmt: skip
                    reports.append(rep)
                    if progress:
                        print(f"pass {p + 1} level {level} {name:12s} cost {c0:.4g} -> {c1:.4g} "
                              f"({nfev} evals, {rep.seconds:.1f} s)", file=sys.stderr)  # fmt: skip
        renders = terms.cache.renders
    return EstimateResult(
        ms.qpos(all_frames), spline_qpos, reports, time.perf_counter() - start, renders, s
    )
