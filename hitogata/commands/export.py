"""``hitogata export``: write a motion as BVH, CSV, NPZ, JSON or MJCF keyframes."""

from __future__ import annotations

import argparse

from hitogata.cli_util import Subparsers, add_command, refuse_overwrite

SUFFIXES = (".bvh", ".csv", ".npz", ".json", ".xml")


def register(sub: Subparsers) -> None:
    p = add_command(
        sub,
        "export",
        "write a motion as .bvh (metres, Y up, for Blender), .csv (deg, m), .npz, "
        ".json (deg per frame) or .xml (the body's MJCF with a <keyframe> per frame)",
        "hitogata export walk.npz --out walk.bvh",
        run,
    )
    p.add_argument("input", help="a motion (.npz, .csv, or a .bvh/.amc to import)")
    p.add_argument("--out", required=True, help="output file: " + ", ".join(SUFFIXES))
    p.add_argument("--force", action="store_true", help="overwrite an existing file")


def run(args: argparse.Namespace) -> int:
    from bodymodel.fileio import check_output_path
    from bodymodel.formats.exports import save_motion_json, save_motion_mjcf
    from bodymodel.formats.motion_files import load_motion, save_motion

    out = check_output_path(args.out, SUFFIXES)
    refuse_overwrite(out, args.force)
    motion = load_motion(args.input)
    ext = out.suffix.lower()
    if ext == ".json":
        save_motion_json(out, motion)
    elif ext == ".xml":
        save_motion_mjcf(out, motion)
    else:
        save_motion(out, motion)
    print(f"wrote {out}: {motion.n_frames} frames at {motion.fps:g} fps")
    return 0
