"""``hitogata info``: frames, rate, body and joint-angle ranges of a motion."""

from __future__ import annotations

import argparse

import numpy as np

from hitogata.cli_util import Subparsers, add_command


def register(sub: Subparsers) -> None:
    p = add_command(
        sub,
        "info",
        "print a motion's frames, fps, duration, body parameters, the range of each hinge "
        "angle (deg) and the hinges outside their model range",
        "hitogata info walk.npz",
        run,
    )
    p.add_argument("input", help="a motion (.npz, .csv, or a .bvh/.amc to import)")


def motion_report(motion) -> str:
    """The text ``hitogata info`` prints for a motion."""
    from bodymodel.ranges import joint_range_deg
    from bodymodel.skeleton import HINGE_NAMES

    b = motion.body
    root = motion.root_pos
    lines = [
        f"frames      {motion.n_frames}",
        f"fps         {motion.fps:g}",
        f"duration    {motion.duration_s:.3f} s",
        f"body        {b.sex}, stature {b.height_m:g} m, mass {b.mass_kg:g} kg",
        "root (m)    "
        + "  ".join(
            f"{a} {lo:.3f}..{hi:.3f}"
            for a, lo, hi in zip("xyz", root.min(0), root.max(0), strict=True)
        ),
        f"{'hinge':<14} {'min deg':>9} {'max deg':>9} {'range deg':>16}  outside",
    ]
    deg = np.rad2deg(motion.hinges)
    outside = []
    for i, name in enumerate(HINGE_NAMES):
        lo, hi = joint_range_deg(name)
        a = deg[:, i]
        n_out = int(np.count_nonzero((a < lo - 1e-9) | (a > hi + 1e-9)))
        flag = f"{n_out} frames" if n_out else ""
        if n_out:
            outside.append(name)
        row = f"{name:<14} {a.min():9.2f} {a.max():9.2f} {f'[{lo:g}, {hi:g}]':>16}  {flag}"
        lines.append(row.rstrip())
    lines.append(
        f"outside their model range: {', '.join(outside)}"
        if outside
        else "all hinges within their model range"
    )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from bodymodel.formats.motion_files import load_motion

    print(motion_report(load_motion(args.input)))
    return 0
