"""Split a walk into independent components, exaggerate one, and interpolate a storyboard.

    python examples/exaggerate_a_component.py

Fits the ICA of a bundled walk (PCA whitening to 90 % of the variance, FastICA), checks
that an unedited motion comes back exactly, doubles component 1 over the middle of the
clip with smooth ramps, and in-betweens a storyboard of every 10th pose three ways.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bodymodel.formats.retarget import import_motion
from bodymodel.poses import poses_from_motion
from estimation import hinge_error_deg
from ica import Gain, MotionICA, edit_motion, interpolate

data = Path(__file__).resolve().parent.parent / "tests" / "data" / "motions"
walk = import_motion(data / "mixamo_walk.bvh").motion
ica = MotionICA.fit([walk], variance=0.9, seed=0)
print(
    f"{ica.n_components} components reach {100 * ica.variance_explained.sum():.1f} % "
    f"of the variance: " + ", ".join(f"{100 * v:.1f} %" for v in ica.variance_explained)
)

back = ica.reconstruct(walk, keep_residual=True)
print(f"reconstruction error with the residual: {np.abs(back.qpos - walk.qpos).max():.1e} rad")

edited = edit_motion(ica, walk, [Gain(1, 2.0, start=15, stop=55, ramp=8)])
change = np.degrees(np.abs(edited.hinges - walk.hinges).max(axis=0))
top = np.argsort(change)[::-1][:3]
names = np.array(ica.signal_names)[top]
print(
    "doubling component 1 changes most: "
    + ", ".join(f"{n} by {c:.1f} deg" for n, c in zip(names, change[top]))
)

# in-sample: the ICA saw these frames; python -m benchmarks.ica_interpolation predicts held-out ones
story = poses_from_motion(walk.qpos, np.arange(0, walk.n_frames, 10), fps=walk.fps)
inner = np.setdiff1d(np.arange(story.frames[-1] + 1), story.frames)
for mode in ("joint", "subspace", "learned"):
    result = interpolate(story, ica, mode=mode)
    err = hinge_error_deg(result.motion.qpos[inner], walk.qpos[inner])
    print(f"storyboard every 10 frames, mode {mode:<8}: mean in-between error {err:.2f} deg")
