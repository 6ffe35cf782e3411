"""Storyboard interpolation on real clips: held-out joint-angle error of every mode.

For each bundled clip (tests/data/motions, imported onto the default body at 30 fps),
keyframes are taken every K = 5, 10, 20 and 30 frames of the predicted part; the frames
between them are held out and predicted by:

- joint linear / joint cubic: straight lines / not-a-knot cubic splines per hinge;
- subspace (lines, smooth): the patent's, keyframes projected into the ICA's subspace;
- exact (lines): subspace plus the interpolated residual; equals joint linear;
- learned: one Gaussian-process prior per independent component (ica.priors), the
  residual by lines (or cubic splines: "cubic res").

Training (ICA at 90% of the variance, and the learned priors): the first half of the
clip, predicting the second half; for the two DeepMimic clips (39 and 25 frames, too
short for a 30-signal covariance on half a clip) the other four clips stacked, predicting
the whole clip. Error: mean |predicted - true| (deg) over held-out frames (between the
first and last keyframe) and over the hinges that move in that clip (std > 1 deg).

Run from the repository root: ``python -m benchmarks.ica_interpolation [--clips NAME ...]``
(a few minutes).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from benchmarks.cases import DATA
from bodymodel import Motion
from bodymodel.formats.retarget import import_motion
from bodymodel.poses import poses_from_motion
from estimation.evaluate import hinge_errors_deg
from ica.interpolation import interpolate
from ica.model import MotionICA
from ica.priors import fit_priors

CLIPS = {
    "cmu_playground": ("cmu_playground.amc", {"asf": DATA / "cmu_playground.asf", "fps": 30}),
    "mocapbank_sample": ("mocapbank_sample.bvh", {}),
    "mixamo_walk": ("mixamo_walk.bvh", {}),
    "deepmimic_walk": ("deepmimic_walk.bvh", {}),
    "deepmimic_run": ("deepmimic_run.bvh", {}),
}
SHORT = ("deepmimic_walk", "deepmimic_run")
GAPS = (5, 10, 20, 30)
MODES = (
    ("joint linear", "joint", False),
    ("joint cubic", "joint", True),
    ("subspace lines", "subspace", False),
    ("subspace smooth", "subspace", True),
    ("exact lines", "exact", False),
    ("learned (GP/IC)", "learned", False),
    ("learned, cubic res", "learned", True),
)


def held_error_deg(pred: Motion, truth: Motion, keys: np.ndarray, cols: np.ndarray) -> float:
    """Mean absolute error (deg) of hinges ``cols`` on the frames that are not ``keys``."""
    n = pred.n_frames
    held = ~np.isin(np.arange(n), keys)
    err = hinge_errors_deg(np.asarray(pred.qpos)[held], np.asarray(truth.qpos)[:n][held])
    return float(err[:, cols].mean())


def run_clip(name: str, motions: dict[str, Motion]) -> dict[str, dict[int, float]]:
    motion = motions[name]
    if name in SHORT:
        train = [m for k, m in motions.items() if k != name]
        test = motion
        how = "other 4 clips"
    else:
        half = motion.n_frames // 2
        train = [motion.frames(0, half)]
        test = motion.frames(half)
        how = f"first half ({half} frames)"
    ica = MotionICA.fit(train)
    t0 = time.perf_counter()
    priors = fit_priors(ica)
    t_fit = time.perf_counter() - t0
    cols = np.flatnonzero(np.degrees(motion.hinges.std(axis=0)) > 1.0)
    print(f"\n{name}: {motion.n_frames} frames; fitted on {how}, predicting {test.n_frames} "
          f"frames; m = {ica.n_components} at 90%; {len(cols)} moving hinges; priors fitted "
          f"in {t_fit:.1f} s")  # fmt: skip
    table: dict[str, dict[int, float]] = {label: {} for label, _, _ in MODES}
    betas_note = []
    for k in GAPS:
        keys = np.arange(0, test.n_frames, k)
        if len(keys) < 2:
            continue
        sb = poses_from_motion(test.qpos, keys, test.fps)
        for label, mode, smooth in MODES:
            res = interpolate(sb, ica, mode=mode, smooth=smooth, priors=priors)
            table[label][k] = held_error_deg(res.motion, test, keys, cols)
            if res.betas is not None and not smooth:
                betas_note.append(
                    f"K={k}: {sum(np.isinf(b) for b in res.betas)}/{len(res.betas)} lines"
                )
    print(f"  {'mode':18s}" + "".join(f"{'K=' + str(k):>9s}" for k in GAPS))
    for label, row in table.items():
        print(
            f"  {label:18s}" + "".join(f"{row[k]:9.2f}" if k in row else f"{'-':>9s}" for k in GAPS)
        )
    print("  learned priors that fell back to straight lines: " + "; ".join(betas_note))
    return table


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.ica_interpolation",
                                     description=__doc__.splitlines()[0])  # fmt: skip
    parser.add_argument("--clips", nargs="*", default=list(CLIPS), choices=list(CLIPS))
    args = parser.parse_args()
    t0 = time.perf_counter()
    motions = {k: import_motion(DATA / f, **kw).motion for k, (f, kw) in CLIPS.items()}
    print(f"imported {len(motions)} clips in {time.perf_counter() - t0:.1f} s; "
          "error = mean |held-out hinge error| (deg) over moving hinges")  # fmt: skip
    tables = {name: run_clip(name, motions) for name in args.clips}
    print("\nmean over clips (each clip weighs the same; clips without that K left out):")
    print(f"  {'mode':18s}" + "".join(f"{'K=' + str(k):>9s}" for k in GAPS))
    for label, _, _ in MODES:
        cells = []
        for k in GAPS:
            vals = [t[label][k] for t in tables.values() if k in t[label]]
            cells.append(f"{np.mean(vals):9.2f}" if vals else f"{'-':>9s}")
        print(f"  {label:18s}" + "".join(cells))
    print(f"\ntotal {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
