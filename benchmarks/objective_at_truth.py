"""Is the optimiser trapped, or is the objective wrong? The objective at the truth.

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

    python benchmarks/objective_at_truth.py --motion procedural:punch --every 15 --noise 3
    python benchmarks/objective_at_truth.py --motion tests/data/motions/deepmimic_walk.bvh
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")
# this script is named like the package it measures: keep its folder off the import path
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from bodymodel.body import get_body  # noqa: E402
from bodymodel.camera.pinhole import Camera  # noqa: E402
from bodymodel.dynamics.inverse import LINK_DOFS  # noqa: E402
from bodymodel.formats.motion_files import load_motion  # noqa: E402
from bodymodel.poses import load_poses  # noqa: E402
from bodymodel.render import BodyRenderer  # noqa: E402
from bodymodel.skeleton import LINKS  # noqa: E402
from bodymodel.video import VideoReader  # noqa: E402
from estimation.refine.link_problem import LinkProblem  # noqa: E402
from estimation.refine.optimizer import EstimateSettings, estimate_motion  # noqa: E402
from estimation.refine.splines import MotionSpline  # noqa: E402
from estimation.refine.video_terms import VideoTerms  # noqa: E402
from estimation.synthetic.synth import synthesise  # noqa: E402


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
            cols = np.arange(LINK_DOFS[li].start, LINK_DOFS[li].stop) + 1
            if li == 0:
                err = {k: float("nan") for k in ("estimate", "spline")}
            else:
                err = {k: float(np.degrees(np.abs(q[inner][:, cols] - truth[inner][:, cols])).mean())
                       for k, q in (("estimate", est), ("spline", spline))}  # fmt: skip
            rows.append((lk.name, err, scores))
    return rows


def key_qpos_full(truth: np.ndarray, keys: np.ndarray, key_qpos: np.ndarray) -> np.ndarray:
    """(F, 37) the truth with the keyframe rows replaced by the given keyframe poses."""
    q = truth.copy()
    q[keys] = key_qpos
    return q


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--motion", required=True, help="motion file or procedural:NAME")
    ap.add_argument("--every", type=int, default=15)
    ap.add_argument("--noise", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--settings", default="{}", help="JSON of EstimateSettings fields")
    args = ap.parse_args(argv)
    import json

    if args.motion.startswith("procedural:"):
        from estimation.synthetic.procedural import PROCEDURAL

        motion = PROCEDURAL[args.motion.split(":", 1)[1]]()
    else:
        motion = load_motion(args.motion)
    body = get_body(motion.body)
    with tempfile.TemporaryDirectory() as tmp:
        res = synthesise(motion, tmp, every=args.every, noise_deg=args.noise, seed=args.seed)
        with VideoReader(res.video) as v:
            frames, fps = v.read(), v.fps
        cam = Camera.load(res.camera)
        poses = load_poses(res.keyframes)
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
