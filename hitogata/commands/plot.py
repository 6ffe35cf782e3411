"""``hitogata plot``: joint angles of a motion over time, one panel per joint."""

from __future__ import annotations

import argparse

from hitogata.cli_util import Subparsers, add_command, refuse_overwrite


def register(sub: Subparsers) -> None:
    p = add_command(sub, "plot", "plot a motion's joint angles over time (deg, one panel per joint)",
                    "hitogata plot walk.npz --out walk_angles.png", run)  # fmt: skip
    p.add_argument("motion", help="motion file (.npz, .csv, .bvh, .amc)")
    p.add_argument("--out", required=True, help="output image (.png, .pdf or .svg)")
    p.add_argument("--title", default="", help="figure title")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")


def run(args: argparse.Namespace) -> int:
    from bodymodel.fileio import check_output_path
    from bodymodel.formats.motion_files import load_motion
    from hitogata.plots import PLOT_SUFFIXES, plot_joint_angles

    path = check_output_path(args.out, PLOT_SUFFIXES)
    refuse_overwrite(path, args.force)
    motion = load_motion(args.motion)
    plot_joint_angles(path, motion, title=args.title)
    print(f"wrote {path}: 10 joints x 3 hinges over {motion.duration_s:.2f} s")
    return 0
