"""Joint torques of a mocap clip, two independent ways, and where they peak.

    python examples/torques_of_a_clip.py [CLIP.bvh]

Imports a BVH onto the default body (1.75 m, 70 kg), computes the floating-base torques
with MuJoCo's ``mj_inverse`` and with the hand-written branch Newton-Euler, checks that
they agree, and prints the peak torque of each joint.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from bodymodel.dynamics.inverse import inverse_dynamics, link_torque_norms
from bodymodel.formats.retarget import import_motion
from bodymodel.skeleton import LINK_NAMES, LINKS

clip = (
    Path(sys.argv[1])
    if len(sys.argv) > 1
    else (Path(__file__).resolve().parent.parent / "tests" / "data" / "motions" / "mixamo_walk.bvh")
)
motion = import_motion(clip, fps=30).motion
mj = inverse_dynamics(None, motion, method="mujoco")
ne = inverse_dynamics(None, motion, method="newton-euler")
print(
    f"{clip.name}: {motion.n_frames} frames at {motion.fps:g} fps, "
    f"{len(mj.frames)} frames with torques (eq 13 needs both neighbours)"
)
print(f"largest |mj_inverse - Newton-Euler| = {np.abs(mj.tau - ne.tau).max():.2e} N m")
peaks = link_torque_norms(mj).max(axis=0)
for link, peak in zip(LINKS, peaks):
    unit = "N, N m (residual wrench)" if link.parent is None else "N m"
    print(f"  {link.joint:<11} ({LINK_NAMES[LINKS.index(link)]:<11}) peak |tau| {peak:8.1f} {unit}")
