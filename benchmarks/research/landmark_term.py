r"""How much does the landmark term help on synthetic video as the landmarks get worse?

Every row renders a synthetic video (``hitogata synth``'s textured body at 320x240, the
clip's keyframes every 15 frames with 3 deg of noise, as in
:mod:`benchmarks.synthetic_video`), makes 2D landmarks from the true body points
(:data:`estimation.body_points.BODY_POINTS` projected through the camera) spoilt as a
pose model spoils them, and estimates the motion with the landmark term at several
weights (0: without landmarks):

- ``px``: Gaussian noise of every landmark (pixels, each axis);
- ``outliers``: the share of landmarks replaced by a random pixel of the image, with
  their confidence kept (a model sure of a wrong answer);
- ``swaps``: the share of frames whose left and right landmarks are exchanged (the pose
  model's typical failure on a side view).

With ``--world-m M`` the rows also get MediaPipe-like metric 3D landmarks (the true body
points in the camera's axes, centred on the hips, with Gaussian noise of M metres per
axis) and the direction term runs at each of ``--direction-weights`` (columns
``w=W d=D``).

Confidence is 0.9 everywhere. The refinement runs without the self-check, so the figures
are the term's own; the patent's terms (luminance, silhouette, torque) stay as they are.
Per row: mean hinge error (deg) and joint position error (mm) of the spline and of each
weight, on the non-keyframes. The weight is chosen on the tuned clips (``--motions
walk,run``) and reported on the others.

Run from the repository root (``results/landmark_term_directions.json`` holds the rows of
the direction term's commands):

    python -m benchmarks.research.landmark_term --motions walk,run --weights 0,0.3,1,3
    python -m benchmarks.research.landmark_term --motions mixamo,punch --weights 0,1 --json out.json
    python -m benchmarks.research.landmark_term --motions walk,mixamo,punch --weights 0.3,3 \
        --conditions 3:0:0 --world-m 0.05 --direction-weights 0,3
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from benchmarks.cases import synthetic_case
from estimation import evaluate_qpos
from estimation.refine import EstimateSettings, LandmarkTargets, estimate_motion
from estimation.synthetic import synthetic_landmarks, synthetic_world_landmarks

CONDITIONS = ((1.0, 0.0, 0.0), (3.0, 0.0, 0.0), (6.0, 0.0, 0.0), (3.0, 0.1, 0.0),
              (3.0, 0.0, 0.05))  # fmt: skip
"""(px, outliers, swaps) of the default rows."""


def columns(weights: list[float], dweights: list[float]) -> list[tuple[str, float, float]]:
    """(name, landmark weight, direction weight) of each column."""
    out = []
    for w in weights:
        for d in dweights if w > 0 else [0.0]:
            out.append((f"w{w:g}" + (f" d{d:g}" if len(dweights) > 1 or d else ""), w, d))
    return out


def run_row(spec: str, every: int, noise: float, cond: tuple[float, float, float],
            weights: list[float], seed: int, world_m: float | None = None,
            dweights: tuple[float, ...] = (0.0,)) -> dict:  # fmt: skip
    """One row: ``spec``'s video, landmarks spoilt as ``cond`` (px, outliers, swaps)
    says, estimated with the landmark term at every weight (and direction weight)."""
    c = synthetic_case(spec, every, noise, seed)
    body, cam, poses, res = c.body, c.camera, c.poses, c.synth
    frames, fps = c.frames, c.fps
    truth = np.asarray(c.motion.qpos)
    lm, conf = synthetic_landmarks(cam, body, truth, *cond, seed=seed + 11)
    world = None
    if world_m is not None:
        world = synthetic_world_landmarks(cam, body, truth, world_m, seed=seed + 13)
    row = {"motion": spec, "every": every, "noise_deg": noise, "px": cond[0],
           "outliers": cond[1], "swaps": cond[2], "world_m": world_m}  # fmt: skip
    for name, w, d in columns(weights, list(dweights)):
        s = EstimateSettings(self_check=False, landmark_weight=w, landmark_direction_weight=d)
        lt = (LandmarkTargets.from_landmarks(lm, conf, s.landmark_sigma, world=world)
              if w > 0 else None)  # fmt: skip
        t0 = time.perf_counter()
        est = estimate_motion(body, cam, frames, poses.frames, poses.qpos, fps, s, landmarks=lt)
        sec = time.perf_counter() - t0
        m = evaluate_qpos(est.qpos, truth, poses.frames, res.visibility, body)
        if "spline" not in row:
            sp = evaluate_qpos(est.spline_qpos, truth, poses.frames, res.visibility, body)
            row["spline"] = {"hinge_deg": sp.hinge_deg, "mpjpe_mm": sp.mpjpe_mm}
        row[name] = {"hinge_deg": m.hinge_deg, "mpjpe_mm": m.mpjpe_mm,
                     "s_per_frame": sec / len(truth)}  # fmt: skip
    return row


def table(rows: list[dict], cols: list[tuple[str, float, float]]) -> str:
    head = ["motion", "px", "outliers", "swaps", "spline deg / mm",
            *[f"{c[0]} deg / mm" for c in cols]]  # fmt: skip
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["motion"], f"{r['px']:g}", f"{r['outliers']:g}", f"{r['swaps']:g}",
                 f"{r['spline']['hinge_deg']:.2f} / {r['spline']['mpjpe_mm']:.0f}"]  # fmt: skip
        cells += [f"{r[c]['hinge_deg']:.2f} / {r[c]['mpjpe_mm']:.0f}" for c, _, _ in cols]
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    for c, _, _ in cols:
        rat = [r[c]["hinge_deg"] / r["spline"]["hinge_deg"] for r in rows]
        mm = [r[c]["mpjpe_mm"] / r["spline"]["mpjpe_mm"] for r in rows]
        out.append(f"{c}: hinge ratio to the spline mean {np.mean(rat):.3f} (worst "
                   f"{np.max(rat):.3f}), joint position ratio mean {np.mean(mm):.3f}")  # fmt: skip
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.research.landmark_term",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--motions", default="walk,run", help="comma-separated benchmark motions")
    ap.add_argument("--weights", default="0,0.3,1,3", help="landmark weights (0: none)")
    ap.add_argument("--every", type=int, default=15)
    ap.add_argument("--noise", type=float, default=3.0, help="keyframe noise (deg)")
    ap.add_argument("--conditions", help="px:outliers:swaps,... (default five rows)")
    ap.add_argument("--json", help="write the rows here")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--world-m", type=float, help="also 3D landmarks, with this noise (m)")
    ap.add_argument("--direction-weights", default="0",
                    help="direction term weights (with --world-m; default 0)")  # fmt: skip
    args = ap.parse_args(argv)
    weights = [float(w) for w in args.weights.split(",")]
    dweights = tuple(float(d) for d in args.direction_weights.split(","))
    cols = columns(weights, list(dweights))
    conds = (CONDITIONS if not args.conditions else
             [tuple(float(v) for v in c.split(":")) for c in args.conditions.split(",")])  # fmt: skip
    rows = []
    for spec in args.motions.split(","):
        for cond in conds:
            rows.append(run_row(spec, args.every, args.noise, cond, weights, args.seed,
                                args.world_m, dweights))  # fmt: skip
            r = rows[-1]
            print(f"{spec} px {cond[0]:g} outliers {cond[1]:g} swaps {cond[2]:g}: spline "
                  f"{r['spline']['hinge_deg']:.2f} " + " ".join(
                      f"{c} {r[c]['hinge_deg']:.2f}" for c, _, _ in cols),
                  file=sys.stderr, flush=True)  # fmt: skip
            if args.json:
                Path(args.json).write_text(json.dumps({"weights": weights, "rows": rows}))
    print(table(rows, cols))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
