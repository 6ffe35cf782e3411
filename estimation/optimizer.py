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

import copy
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

from bodymodel.body import Body
from bodymodel.camera import Camera
from bodymodel.errors import InputError
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import LINK_NAMES, links_at_level
from estimation.link_problem import LinkProblem
from estimation.occlusion import DepthCache
from estimation.search import smooth_path
from estimation.self_check import (
    TRUST_WEIGHTS,
    LinkTrust,
    SelfCheck,
    choose_weight,
    held_out_folds,
    hinge_abs_deg,
    link_sq_errors,
)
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


@dataclass
class _Run:
    """One estimate in progress: its keyframes, its spline, its own depth cache.

    The real run uses every keyframe; a self-check fold leaves some out and measures
    itself at them (``held``: frame numbers, ``held_qpos``: (n, 37) their poses).
    """

    keys: np.ndarray
    ms0: MotionSpline
    ms: MotionSpline
    terms: VideoTerms
    held: np.ndarray
    held_qpos: np.ndarray
    seconds: float = 0.0


def _new_run(terms: VideoTerms, renderer: BodyRenderer, s: EstimateSettings, keys: np.ndarray,
             key_qpos: np.ndarray, held: np.ndarray | None = None) -> _Run:  # fmt: skip
    keep = np.ones(len(keys), bool)
    if held is not None:
        keep[held] = False
    ms0 = MotionSpline.from_keyframes(keys[keep], key_qpos[keep]).subdivide_every(s.knot_step)
    t = copy.copy(terms)  # the frames are shared, the depth of the estimate is not
    t.cache = DepthCache(renderer, terms.body, s.move_px)
    return _Run(keys[keep], ms0, ms0, t, keys[~keep], key_qpos[~keep])


def _solve_link(run: _Run, s: EstimateSettings, li: int, fps: float
                ) -> tuple[LinkProblem, np.ndarray, np.ndarray, int, dict[str, float]]:  # fmt: skip
    """Solve one link in one run: ``(problem, start x0, solution x, evaluations, terms at x0)``."""
    t0 = time.perf_counter()
    prob = LinkProblem(run.terms, s, run.ms, run.ms0, li, run.keys, fps)
    before = prob.terms(prob.x0)
    start_x, n_coarse = None, 0
    if s.coarse_blur_px > 0:
        # coarse to fine: a blurred image first widens the basin of attraction (a shank
        # can be 10 pixels off the spline)
        coarse = LinkProblem(run.terms, s, run.ms, run.ms0, li, run.keys, fps, coarse=True)
        start_x, _, _, n_coarse = coarse.solve()
    x, _, _, nfev = prob.solve(start_x)
    run.seconds += time.perf_counter() - t0
    return prob, prob.x0, x, nfev + n_coarse, before


def _blend(x0: np.ndarray, x: np.ndarray, w: float) -> np.ndarray:
    return x0 + w * (x - x0)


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

    With ``settings.self_check`` (the default) two more estimates run in step with the
    real one, each without half of the inner keyframes; after each link's solve the
    held-out keyframes decide how far the real run trusts the image for that link
    (:mod:`estimation.self_check`).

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
        The estimate, the spline it started from, per-link reports and the self-check.
    """
    s = settings or EstimateSettings()
    start = time.perf_counter()
    n = len(frames)
    keys = np.asarray(key_frames, dtype=np.int64)
    key_qpos = np.asarray(key_qpos, dtype=np.float64)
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
        main = _Run(keys, ms0, ms0, terms, keys[:0], key_qpos[:0])
        folds = [_new_run(terms, renderer, s, keys, key_qpos, h)
                 for h in (held_out_folds(len(keys)) if s.self_check else [])]  # fmt: skip
        trust: list[LinkTrust] = []
        for p in range(s.passes):
            for level in range(4):
                for run in (main, *folds):
                    run.terms.cache.update(run.ms.qpos(all_frames))
                for name in links_at_level(level):
                    li = LINK_NAMES.index(name)
                    w = _trust_from_folds(folds, s, li, fps, trust, name)
                    t0 = time.perf_counter()
                    if w == 0.0:
                        # the held-out keyframes say the image misleads here: keep the spline
                        reports.append(LinkReport(level, name, 0.0, 0.0, 0, 0.0, 0, {}, {}, 0.0))
                        if progress:
                            print(f"pass {p + 1} level {level} {name:12s} kept the spline "
                                  "(self-check)", file=sys.stderr)  # fmt: skip
                        continue
                    prob, x0, x, nfev, before = _solve_link(main, s, li, fps)
                    xw = _blend(x0, x, w)
                    c0, c1 = prob.cost(x0), prob.cost(xw)
                    if not c1 <= c0:  # a blend is kept only if it is not worse either
                        xw, c1 = x0, c0
                    main.ms = prob.updated(xw)
                    rep = LinkReport(level, name, c0, c1, nfev, time.perf_counter() - t0, len(x),
                                     before, prob.terms(xw), w)  # fmt: skip
                    reports.append(rep)
                    if progress:
                        print(f"pass {p + 1} level {level} {name:12s} cost {c0:.4g} -> {c1:.4g} "
                              f"(trust {w:g}, {nfev} evals, {rep.seconds:.1f} s)",
                              file=sys.stderr)  # fmt: skip
        renders = sum(r.terms.cache.renders for r in (main, *folds))
    check = None
    if folds:
        held = np.concatenate([r.held for r in folds])
        truth = np.concatenate([r.held_qpos for r in folds])
        spl = np.concatenate([r.ms0.qpos(r.held) for r in folds])
        ref = np.concatenate([r.ms.qpos(r.held) for r in folds])
        check = SelfCheck(len(held), len(folds), hinge_abs_deg(spl, truth),
                          hinge_abs_deg(ref, truth), tuple(trust),
                          sum(r.seconds for r in folds))  # fmt: skip
        if progress:
            print(check.summary(), file=sys.stderr)
    return EstimateResult(main.ms.qpos(all_frames), spline_qpos, reports,
                          time.perf_counter() - start, renders, s, check)  # fmt: skip


def _trust_from_folds(folds: list[_Run], s: EstimateSettings, li: int, fps: float,
                      trust: list[LinkTrust], name: str) -> float:  # fmt: skip
    """Solve link ``li`` in every fold; the weight the real run should give the image.

    Each fold goes on with the weight the other fold's held-out errors pick
    (cross-fitting; a single fold uses its own); the real run gets the weight of the
    errors summed over the folds. Without folds the image is trusted fully (1.0).
    """
    if not folds:
        return 1.0
    errs, cands = [], []
    for run in folds:
        prob, x0, x, _, _ = _solve_link(run, s, li, fps)
        c = [_blend(x0, x, w) for w in TRUST_WEIGHTS]
        ms_c = [prob.updated(xc) for xc in c]
        errs.append(np.array([link_sq_errors(m.qpos(run.held), run.held_qpos, li).sum()
                              for m in ms_c]))  # fmt: skip
        cands.append(ms_c)
    total = np.sum(errs, axis=0)
    for i, run in enumerate(folds):
        other = total - errs[i] if len(folds) > 1 else errs[i]
        run.ms = cands[i][TRUST_WEIGHTS.index(choose_weight(other))]
    w = choose_weight(total)
    trust.append(LinkTrust(name, w, tuple(float(e) for e in total)))
    return w
