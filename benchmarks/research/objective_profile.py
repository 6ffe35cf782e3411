"""How sharply does the image say where a link is, as its flexion is shifted?

Every link of a synthetic video's motion is put at the truth (the spline through the
keyframes with its other control values fitted to the true motion, as in
:mod:`benchmarks.research.start_at_truth`); then one link's flexion is shifted by the
same angle in every frame that is not a keyframe, and the link's image terms (luminance against the
keyframes' templates, silhouette, cover; no torque, no prior) are summed over those
frames, on the link's own surface, as the search scores them. Printed per shift as a
share of the cost at the truth: a sharp minimum at 0 means the image pins the link
there; a flat profile means it hardly tells a 40-degree error from the truth. Also: how
many frames would pick a shift other than 0 on their own.

Run from the repository root:

    python -m benchmarks.research.objective_profile --motion run --links upper_arm_l,upper_arm_r,thigh_r
    python -m benchmarks.research.objective_profile --motion run --lighting flat
    python -m benchmarks.research.objective_profile --motion run --settings '{"shading": true}'

``--lighting flat`` renders the video with ambient light only (no surface changes
brightness as it turns); the default renders it lit as every benchmark does. With
``"shading": true`` the estimator's shading fit (:mod:`estimation.refine.terms.shading`)
is used when it passes its test, as in an estimate. Motions are those of :mod:`benchmarks.cases`.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from benchmarks.cases import synthetic_case
from benchmarks.research.start_at_truth import truth_fitted
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import LINK_NAMES
from estimation.refine.link_problem import LinkProblem
from estimation.refine.optimizer import shading_line
from estimation.refine.settings import EstimateSettings
from estimation.refine.splines import MotionSpline
from estimation.refine.video_terms import VideoTerms
from estimation.synthetic import LIGHTINGS

_FLEXION = 1
"""The flexion among a link's three hinge channels (its middle hinge)."""


def profile(problem: LinkProblem, keys: np.ndarray, shifts_deg: np.ndarray
            ) -> tuple[np.ndarray, int]:  # fmt: skip
    """The link's summed image cost at each flexion shift (a share of that at no shift)
    and the number of non-keyframes whose own cost is least at a shift other than 0."""
    values = problem.channel_values(problem.x0)
    cy = _FLEXION
    rest = np.ones(problem.n_frames, bool)
    rest[keys] = False
    table = []
    for d in np.deg2rad(shifts_deg):
        v = values.copy()
        v[rest, cy] += d
        table.append(problem.frame_costs_from_values(v, torque=False, owner=problem.link)[rest])
    table = np.array(table)
    zero = int(np.argmin(np.abs(shifts_deg)))
    return table.sum(1) / table[zero].sum(), int((np.argmin(table, 0) != zero).sum())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.research.objective_profile",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--motion", default="run")
    ap.add_argument("--links", default="upper_arm_l,upper_arm_r,thigh_r")
    ap.add_argument("--every", type=int, default=15)
    ap.add_argument("--noise", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--lighting", default="lit", choices=LIGHTINGS)
    ap.add_argument("--settings", default="{}", help="JSON of EstimateSettings fields")
    args = ap.parse_args(argv)
    links = args.links.split(",")
    bad = [n for n in links if n not in LINK_NAMES[1:]]
    if bad:
        raise SystemExit(f"--links: not a link below the pelvis: {', '.join(bad)}")
    c = synthetic_case(args.motion, args.every, args.noise, args.seed, lighting=args.lighting)
    s = EstimateSettings(**{**json.loads(args.settings), "self_check": False})
    truth = np.asarray(c.motion.qpos)
    keys, key_qpos = c.poses.frames, c.poses.qpos
    frames = np.arange(len(truth))
    ms0 = MotionSpline.from_keyframes(keys, key_qpos).subdivide_every(s.knot_step)
    start = truth_fitted(ms0, truth)
    shifts = np.arange(-40.0, 40.1, 5.0)
    with BodyRenderer(c.body, c.camera, fast=True) as renderer:
        terms = VideoTerms(c.body, c.camera, c.frames, s, renderer)
        terms.cache.update(start.qpos(frames))
        line = "shading: off"
        if s.shading:
            line = shading_line(terms.fit_shading(keys, start.qpos(keys), s))
        print(f"{args.motion}, every {args.every}, noise {args.noise:g}, {args.lighting} light; {line}")
        print("| link | " + " | ".join(f"{d:+.0f}" for d in shifts) + " | frames preferring a shift |")
        print("|---|" + "---|" * (len(shifts) + 1))
        for name in links:
            prob = LinkProblem(terms, s, start, ms0, LINK_NAMES.index(name), keys, c.fps)
            share, moved = profile(prob, keys, shifts)
            print(f"| {name} | " + " | ".join(f"{v:.2f}" for v in share)
                  + f" | {moved} of {len(truth) - len(keys)} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
