"""Benchmark of motion from video: spline vs luminance vs patent on synthetic videos.

Clips (tests/data/motions, imported by :func:`bodymodel.retarget.import_motion`):

- walk: deepmimic_walk.bvh, one 39-frame cycle, closed (the drift between its last and
  first frame spread linearly over the cycle) and tiled 3 times on a treadmill (the
  root's mean forward velocity taken out, which leaves accelerations and torques as
  they were): 115 frames;
- run: deepmimic_run.bvh, 25 frames, closed and tiled 4 times on a treadmill: 97 frames;
- cmu: cmu_playground.asf/.amc at 30 fps, the 10-second part from frame 120 (300
  frames; it turns by up to 120 degrees from its mean heading).

Each clip is rendered at 320x240 (``hitogata synth``'s textured body; its default
camera, a three-quarter view from the front left as close as the motion allows),
keyframes every 10, 15 and 30 frames, keyframe noise 0 and 3 degrees; every method
estimates from the same video and keyframes. Printed: mean hinge-angle error (deg) on
the non-keyframes, seconds per frame, and the error on links under 30 % visible. A
method named with ``-free`` (``patent-free``) lets the keyframe values move (the
``free_keys`` setting, for keyframes known to be noisy) and runs on the noisy rows only.

    python benchmarks/estimation.py --quick        # walk and run, every 15, noise 0 and 3
    python benchmarks/estimation.py                # everything (long on 2 cores)
    python benchmarks/estimation.py --methods spline,luminance,patent,patent-free
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

os.environ.setdefault("MUJOCO_GL", "egl")
# this script is named like the package it measures: keep its folder off the import path
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from bodymodel.body import get_body  # noqa: E402
from bodymodel.motion import Motion  # noqa: E402
from bodymodel.poses import load_poses  # noqa: E402
from bodymodel.retarget import import_motion  # noqa: E402
from estimation.evaluate import evaluate_qpos  # noqa: E402
from estimation.optimizer import EstimateSettings, estimate_motion  # noqa: E402
from estimation.synth import synthesise  # noqa: E402
from estimation.video import VideoReader  # noqa: E402

DATA = Path(__file__).resolve().parent.parent / "tests" / "data" / "motions"
# a method name ending so: the keyframes are treated as measurements (``free_keys``), on
# the rows with noisy keyframes only
FREE = "-free"


def tile_cycle(motion: Motion, copies: int, treadmill: bool = True) -> Motion:
    """A looping cycle closed (its end drift spread linearly) and repeated ``copies`` times.

    With ``treadmill`` the root's mean horizontal velocity is taken out (a treadmill):
    accelerations, and so the torques, are unchanged, and a fixed camera can frame the
    body closely (a 12 m run framed whole leaves the runner 24 pixels tall at 320x240).
    """
    q = np.array(motion.qpos)
    n = len(q)
    s = (np.arange(n) / (n - 1))[:, None]
    closed = q.copy()
    closed[:, 7:] += s * (q[0, 7:] - q[-1, 7:])
    closed[:, 2] += s[:, 0] * (q[0, 2] - q[-1, 2])
    rots = Rotation.from_quat(q[:, 3:7], scalar_first=True)
    fix = (rots[-1].inv() * rots[0]).as_rotvec()
    closed[:, 3:7] = (rots * Rotation.from_rotvec(s * fix)).as_quat(scalar_first=True)
    step = q[-1, 0:2] - q[0, 0:2]
    if treadmill:
        closed[:, 0:2] -= s * step
        step = np.zeros(2)
    parts = []
    for i in range(copies):
        c = closed[:-1].copy()
        c[:, 0:2] += i * step
        parts.append(c)
    last = closed[-1:].copy()
    last[:, 0:2] += (copies - 1) * step
    return Motion.from_qpos(np.vstack([*parts, last]), motion.fps, motion.body)


def clips(quick: bool) -> dict[str, Motion]:
    out = {
        "walk": tile_cycle(import_motion(DATA / "deepmimic_walk.bvh").motion, 3),
        "run": tile_cycle(import_motion(DATA / "deepmimic_run.bvh").motion, 4),
    }
    if not quick:
        cmu = import_motion(
            DATA / "cmu_playground.amc", asf=DATA / "cmu_playground.asf", fps=30
        ).motion
        out["cmu"] = cmu.frames(120, 420)
    return out


def run_case(motion: Motion, every: int, noise: float, methods: list[str], settings: dict,
             seed: int) -> dict:  # fmt: skip
    body = get_body(motion.body)
    with tempfile.TemporaryDirectory() as tmp:
        res = synthesise(
            motion, tmp, every=every, noise_deg=noise, width=320, height=240, seed=seed
        )
        with VideoReader(res.video) as v:
            frames = v.read()
            fps = v.fps
        from bodymodel.camera import Camera

        cam = Camera.load(res.camera)
        poses = load_poses(res.keyframes)
    out = {}
    for method in methods:
        if method.endswith(FREE):
            if noise == 0:
                continue  # clean keyframes: nothing to correct
            s = EstimateSettings(method=method[: -len(FREE)], free_keys=True, **settings)
        else:
            s = EstimateSettings(method=method, **settings)
        t0 = time.perf_counter()
        est = estimate_motion(body, cam, frames, poses.frames, poses.qpos, fps, s)
        sec = time.perf_counter() - t0
        m = evaluate_qpos(est.qpos, np.asarray(motion.qpos), poses.frames, res.visibility, body)
        out[method] = {"hinge_deg": m.hinge_deg, "s_per_frame": sec / motion.n_frames,
                       "occluded_deg": m.occluded_deg, "occluded_pairs": m.occluded_pairs,
                       "mpjpe_mm": m.mpjpe_mm, "root_mm": m.root_mm}  # fmt: skip
        print(f"  {method:9s} hinge {m.hinge_deg:5.2f} deg  occluded {m.occluded_deg:5.2f} deg "
              f"({m.occluded_pairs})  joints {m.mpjpe_mm:5.1f} mm  {sec / motion.n_frames:.2f} s/frame",
              file=sys.stderr, flush=True)  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--quick", action="store_true", help="walk and run, keyframes every 15")
    ap.add_argument("--clips", help="comma-separated subset of walk,run,cmu")
    ap.add_argument("--every", help="comma-separated keyframe spacings (default 10,15,30)")
    ap.add_argument("--noise", help="comma-separated noise levels in deg (default 0,3)")
    ap.add_argument("--methods", default="spline,luminance,patent")
    ap.add_argument("--settings", default="{}", help="JSON of EstimateSettings fields")
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    every = [int(x) for x in (args.every or ("15" if args.quick else "10,15,30")).split(",")]
    noise = [float(x) for x in (args.noise or "0,3").split(",")]
    methods = args.methods.split(",")
    settings = json.loads(args.settings)
    all_clips = clips(args.quick and not args.clips)
    if args.clips:
        all_clips = {k: v for k, v in clips(False).items() if k in args.clips.split(",")}
    results = []
    for name, motion in all_clips.items():
        for k in every:
            for s in noise:
                print(
                    f"{name} ({motion.n_frames} frames) every {k} noise {s:g} deg",
                    file=sys.stderr,
                    flush=True,
                )
                r = run_case(motion, k, s, methods, settings, args.seed)
                results.append(
                    {"clip": name, "frames": motion.n_frames, "every": k, "noise_deg": s, **r}
                )
    # (header word, methods, cell) for each group of columns; "-" where a method did not run
    columns = [
        ("deg", methods, lambda x: f"{x['hinge_deg']:.2f}"),
        ("s/frame", [m for m in methods if m != "spline"], lambda x: f"{x['s_per_frame']:.2f}"),
        ("occluded deg", methods, lambda x: f"{x['occluded_deg']:.2f} ({x['occluded_pairs']})"),
        ("joints mm", methods, lambda x: f"{x['mpjpe_mm']:.1f}"),
    ]
    head = ["clip", "frames", "every", "noise deg"]
    head += [f"{m} {word}" for word, ms, _ in columns for m in ms]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in results:
        cells = [r["clip"], str(r["frames"]), str(r["every"]), f"{r['noise_deg']:g}"]
        cells += [cell(r[m]) if m in r else "-" for _, ms, cell in columns for m in ms]
        print("| " + " | ".join(cells) + " |")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
