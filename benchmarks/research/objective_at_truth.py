"""Is the optimiser trapped, or is the objective wrong, link by link?

For each link, its data terms (luminance, silhouette, torque: what the optimiser
minimises, without the priors) are evaluated with the link's own channels set to the
truth, to the refinement's estimate and to the spline, while every other link is held
at the truth (the depth and masks rendered at the truth too), and the keyframes keep the
values the estimator was given (its luminance templates are lifted there). Per link:

- ``truth < estimate``: the objective prefers the truth, so the search or the local
  solve missed it (trapped);
- ``truth >= estimate``: the estimate is at least as good for the objective as the
  truth: the objective itself is wrong there (thin links, blur, a template lifted at
  another pose ...).

The video is rendered as ``hitogata synth`` renders it (:func:`benchmarks.cases.render_case`).
Run from the repository root:

    python -m benchmarks.research.objective_at_truth --motion procedural:punch --every 15 --noise 3
    python -m benchmarks.research.objective_at_truth --motion tests/data/motions/deepmimic_walk.bvh
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from benchmarks.cases import render_case
from bodymodel.dynamics.inverse import LINK_DOFS
from bodymodel.formats.motion_files import load_motion
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import HINGE_DOF, LINKS
from estimation.evaluate import hinge_errors_deg
from estimation.refine import EstimateSettings, estimate_motion
from estimation.refine.link_problem import LinkProblem
from estimation.refine.splines import MotionSpline
from estimation.refine.video_terms import VideoTerms
from estimation.synthetic import PROCEDURAL


def link_values(ms: MotionSpline, qpos: np.ndarray, link: int,
                frames: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """(F, nch) a link's channel values of poses (F, 37) at ``frames`` (default 0..F-1)
    in the frame of ``ms``."""
    frames = np.arange(len(qpos)) if frames is None else frames
    v = ms.qpos_to_values(qpos, frames)
    return v[:, LINK_DOFS[link].start : LINK_DOFS[link].stop]


def objective_table(body, camera, frames, keys, key_qpos, truth, est, spline, fps, s):
    """Rows per link: its own-DOF error (deg) and data terms at truth, estimate, spline."""
    n = len(truth)
    ms_truth = MotionSpline.from_keyframes(np.arange(n), truth)
    inner = np.setdiff1d(np.arange(n), keys)
    rows = []
    with BodyRenderer(body, camera, fast=True) as renderer:
        terms = VideoTerms(body, camera, frames, s, renderer)
        terms.cache.update(truth)
        given = key_qpos_full(truth, keys, key_qpos)  # the keyframes the estimator had
        for li, lk in enumerate(LINKS):
            prob = LinkProblem(terms, s, ms_truth, ms_truth, li, keys, fps)
            scores = {}
            for name, q in (("truth", truth), ("estimate", est), ("spline", spline)):
                # the image terms compare with templates lifted at the given keyframes,
                # so the keyframe rows are those; the torques are of the motion itself
                v = link_values(ms_truth, q, li)
                lum_v = v.copy()
                lum_v[keys] = link_values(ms_truth, given[keys], li, keys)
                scores[name] = prob.data_terms(lum_v, v)
            if li == 0:
                err = {k: float("nan") for k in ("estimate", "spline")}
            else:  # the link's own hinges (hinge index = DOF index - HINGE_DOF)
                own = slice(LINK_DOFS[li].start - HINGE_DOF, LINK_DOFS[li].stop - HINGE_DOF)
                err = {k: float(hinge_errors_deg(q[inner], truth[inner])[:, own].mean())
                       for k, q in (("estimate", est), ("spline", spline))}  # fmt: skip
            rows.append((lk.name, err, scores))
    return rows


def key_qpos_full(truth: np.ndarray, keys: np.ndarray, key_qpos: np.ndarray) -> np.ndarray:
    """(F, 37) the truth with the keyframe rows replaced by the given keyframe poses."""
    q = truth.copy()
    q[keys] = key_qpos
    return q


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.research.objective_at_truth",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--motion", required=True, help="motion file or procedural:NAME")
    ap.add_argument("--every", type=int, default=15)
    ap.add_argument("--noise", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--settings", default="{}", help="JSON of EstimateSettings fields")
    args = ap.parse_args(argv)
    if args.motion.startswith("procedural:"):
        motion = PROCEDURAL[args.motion.split(":", 1)[1]]()
    else:
        motion = load_motion(args.motion)
    c = render_case(motion, args.every, args.noise, args.seed)
    body, cam, frames, fps, poses = c.body, c.camera, c.frames, c.fps, c.poses
    s = EstimateSettings(**{"self_check": False, **json.loads(args.settings)})
    out = estimate_motion(body, cam, frames, poses.frames, poses.qpos, fps, s)
    truth = np.asarray(motion.qpos)
    rows = objective_table(body, cam, frames, poses.frames, poses.qpos, truth, out.qpos,
                           out.spline_qpos, fps, s)  # fmt: skip
    print(f"{args.motion}: keyframes every {args.every}, noise {args.noise:g} deg; data terms "
          "with the other links at the truth (lum / sil / torque)")  # fmt: skip
    print("| link | spline deg | estimate deg | J truth | J estimate | J spline | verdict |")
    print("|---|---|---|---|---|---|---|")
    for name, err, sc in rows:
        tot = {k: sum(v.values()) for k, v in sc.items()}
        verdict = "trapped" if tot["truth"] < tot["estimate"] else "objective wrong"

        def cell(k: str, sc=sc, tot=tot) -> str:
            parts = " / ".join(f"{v:.3g}" for v in sc[k].values())
            return f"{tot[k]:.3g} ({parts})"

        print(f"| {name} | {err['spline']:.2f} | {err['estimate']:.2f} | {cell('truth')} | "
              f"{cell('estimate')} | {cell('spline')} | {verdict} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
