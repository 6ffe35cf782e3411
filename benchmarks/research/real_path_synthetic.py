"""Does the real-video path (keyframes fitted to landmarks) work where the truth is known?

:mod:`benchmarks.real_video` measures the real path (landmarks, automatic keyframes
fitted to them, the estimate with the landmark term) on one real recording, whose
cam01 chose its defaults. This runs the same path where the truth is known, on motions
the real recording does not contain: each row renders a synthetic video (320x240, as
:mod:`benchmarks.synthetic_video`), makes the pose model's output from the true body points
(2D landmarks with ``--px`` of noise, 3D landmarks in the camera's axes with ``--world-m``
of noise, confidence 0.9), picks ``--auto`` keyframes from the landmarks
(:func:`estimation.acquisition.auto_keyframes.auto_keyframes`), fits the body at them
(:func:`estimation.realvideo.keyframe_fit.fit_keyframes`) and estimates:

- ``spline``: the spline through the fitted keyframes;
- ``before``: the estimate as it was before the real-video defaults of this version
  (landmark weight 0.3, no direction term, the fitted keyframes held exactly);
- ``now``: the defaults (landmark weight 3, direction weight 3, the fitted keyframes'
  weight 0.5, as ``hitogata keyframes`` writes them).

Scored on every frame against the truth: the mean hinge error (deg), the joint position
error (mm, the 12 joints of the real benchmark) and its PA-MPJPE (per-frame similarity).

Run from the repository root (``results/real_path_synthetic.json`` holds the default rows):

    python -m benchmarks.research.real_path_synthetic --motions punch,kick,jump
    python -m benchmarks.research.real_path_synthetic --json out.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from benchmarks.cases import synthetic_case
from benchmarks.real_video import JOINT_POINTS, procrustes_error
from estimation.acquisition import auto_keyframes
from estimation.body_points import body_points
from estimation.evaluate import hinge_error_deg
from estimation.realvideo import FITTED_KEY_WEIGHT, fit_keyframes
from estimation.refine import EstimateSettings, LandmarkTargets, estimate_motion
from estimation.synthetic import synthetic_landmarks, synthetic_world_landmarks

MOTIONS = "walk,mixamo,punch,kick,jump,cartwheel~front,spin"
VARIANTS = {
    "before": ({"landmark_weight": 0.3, "landmark_direction_weight": 0.0}, 1.0),
    "now": ({}, FITTED_KEY_WEIGHT),
}
"""name: (EstimateSettings fields, weight of the fitted keyframes)."""


def scores(qpos: np.ndarray, truth: np.ndarray, body) -> dict[str, float]:
    """Hinge error (deg), joint error and PA-MPJPE (mm) of (F, 37) poses against the truth."""
    a = body_points(body, qpos)[:, JOINT_POINTS]
    b = body_points(body, truth)[:, JOINT_POINTS]
    return {"hinge_deg": hinge_error_deg(qpos, truth),
            "mpjpe_mm": float(np.linalg.norm(a - b, axis=-1).mean() * 1e3),
            "pa_mpjpe_mm": float(np.nanmean(procrustes_error(a, b)) * 1e3)}  # fmt: skip


def run_row(spec: str, auto: int, px: float, world_m: float, seed: int) -> dict:
    """One row: ``spec``'s video and landmarks, keyframes fitted, estimated by each of
    :data:`VARIANTS`."""
    c = synthetic_case(spec, 15, 0.0, seed)
    body, cam, frames, fps = c.body, c.camera, c.frames, c.fps
    truth = np.asarray(c.motion.qpos)
    lm, conf = synthetic_landmarks(cam, body, truth, px, seed=seed + 11)
    world = synthetic_world_landmarks(cam, body, truth, world_m, seed=seed + 13)
    keys = auto_keyframes(lm, conf, np.ones(len(lm), bool), auto)
    t0 = time.perf_counter()
    fit = fit_keyframes(body, cam, lm[keys], conf[keys], world[keys])
    row = {"motion": spec, "frames": len(truth), "keyframes": keys.tolist(), "px": px,
           "world_m": world_m, "fit_s_per_key": (time.perf_counter() - t0) / len(keys)}  # fmt: skip
    for name, (fields, key_w) in VARIANTS.items():
        s = EstimateSettings(**fields)
        lt = LandmarkTargets.from_landmarks(lm, conf, s.landmark_sigma, world=world)
        t0 = time.perf_counter()
        est = estimate_motion(body, cam, frames, keys, fit.qpos, fps, s, landmarks=lt,
                              key_weights=np.full(len(keys), key_w))  # fmt: skip
        row[name] = {**scores(est.qpos, truth, body),
                     "s_per_frame": (time.perf_counter() - t0) / len(truth)}  # fmt: skip
        if "spline" not in row:
            row["spline"] = scores(est.spline_qpos, truth, body)
    return row


def table(rows: list[dict]) -> str:
    cols = ("spline", *VARIANTS)
    out = ["| motion | frames | " + " | ".join(f"{c} deg / mm / PA mm" for c in cols) + " |",
           "|---|---|" + "---|" * len(cols)]  # fmt: skip
    for r in rows:
        cells = [f"{r[c]['hinge_deg']:.2f} / {r[c]['mpjpe_mm']:.0f} / {r[c]['pa_mpjpe_mm']:.0f}"
                 for c in cols]  # fmt: skip
        out.append(f"| {r['motion']} | {r['frames']} | " + " | ".join(cells) + " |")
    out.append("")
    for c in VARIANTS:
        pa = [r[c]["pa_mpjpe_mm"] / r["spline"]["pa_mpjpe_mm"] for r in rows]
        hg = [r[c]["hinge_deg"] / r["spline"]["hinge_deg"] for r in rows]
        out.append(f"{c}: PA-MPJPE ratio to the spline mean {np.mean(pa):.3f} (worst "
                   f"{np.max(pa):.3f}); hinge ratio mean {np.mean(hg):.3f} (worst "
                   f"{np.max(hg):.3f})")  # fmt: skip
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.research.real_path_synthetic",
                                 description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--motions", default=MOTIONS, help=f"benchmark motions (default {MOTIONS})")
    ap.add_argument("--auto", type=int, default=8, help="automatic keyframes (default 8)")
    ap.add_argument("--px", type=float, default=3.0, help="2D landmark noise (px, default 3)")
    ap.add_argument("--world-m", type=float, default=0.05,
                    help="3D landmark noise (m per axis, default 0.05)")  # fmt: skip
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", help="write the rows here")
    args = ap.parse_args(argv)
    rows = []
    for spec in args.motions.split(","):
        rows.append(run_row(spec, args.auto, args.px, args.world_m, args.seed))
        r = rows[-1]
        print(f"{spec}: PA-MPJPE spline {r['spline']['pa_mpjpe_mm']:.0f} " + " ".join(
              f"{c} {r[c]['pa_mpjpe_mm']:.0f}" for c in VARIANTS) + " mm; hinge spline "
              f"{r['spline']['hinge_deg']:.2f} " + " ".join(
              f"{c} {r[c]['hinge_deg']:.2f}" for c in VARIANTS), file=sys.stderr, flush=True)  # fmt: skip
        if args.json:
            Path(args.json).write_text(json.dumps(rows))
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
