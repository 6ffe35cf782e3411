"""``hitogata interpolate``: a storyboard (keyframe poses) to a motion, in the component space."""

from __future__ import annotations

import argparse

import numpy as np

from bodymodel.errors import InputError
from hitogata import options as opt
from hitogata.cli_util import Subparsers, add_command, refuse_overwrite


def register(sub: Subparsers) -> None:
    p = add_command(
        sub, "interpolate",
        "in-between a storyboard of keyframe poses: in the ICA's component space (subspace, "
        "the patent's; exact; learned, one Gaussian-process prior per component) or in "
        "joint space (joint)",
        "hitogata interpolate storyboard.json --ica walk_ica.npz --mode learned --out M.npz",
        run,
    )  # fmt: skip
    p.add_argument("storyboard", help="pose file (JSON, format hitogata-poses)")
    p.add_argument("--ica", help="ICA .npz from `hitogata ica fit` (all modes but joint)")
    p.add_argument("--mode", choices=("subspace", "exact", "learned", "joint"), default="subspace",
                   help="subspace (default): keyframes projected on the components, residual "
                   "dropped; exact: residual interpolated too (equals joint); learned: a "
                   "learned prior per component; joint: joint angles directly")  # fmt: skip
    p.add_argument("--smooth", action="store_true",
                   help="cubic splines instead of straight lines")  # fmt: skip
    p.add_argument(
        "--fps",
        type=opt.FPS,
        help="frame rate of the result (default the storyboard's, else the ICA's)",
    )
    p.add_argument("--out", required=True, help="output motion (.npz, .csv)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")


def run(args: argparse.Namespace) -> int:
    from bodymodel.fileio import check_output_path
    from bodymodel.formats.motion_files import save_motion
    from bodymodel.poses import load_poses
    from ica.interpolation import interpolate
    from ica.model import MotionICA

    out = check_output_path(args.out, (".npz", ".csv"))
    refuse_overwrite(out, args.force)
    if args.fps is not None and not (np.isfinite(args.fps) and args.fps > 0):
        raise InputError(f"--fps must be a positive number, got {args.fps}")
    if args.ica is None and args.mode != "joint":
        raise InputError(f"--mode {args.mode} needs --ica ICA.npz")
    poses = load_poses(args.storyboard)
    ica = MotionICA.load(args.ica) if args.ica else None
    res = interpolate(poses, ica, mode=args.mode, smooth=args.smooth, fps=args.fps)
    save_motion(out, res.motion)
    line = "splines" if args.smooth else "straight lines"
    if args.mode == "learned":
        line = f"residual by {line}"
    print(f"wrote {out}: {res.motion.n_frames} frames at {res.motion.fps:g} fps from "
          f"{len(poses)} keyframes, mode {args.mode} ({line})")  # fmt: skip
    if args.mode == "subspace":
        print(f"keyframes met up to their projection error: RMS over signals "
              f"{np.degrees(res.keyframe_error).mean():.3f} deg mean, "
              f"{res.keyframe_error_max_deg:.3f} deg worst")  # fmt: skip
    if res.betas is not None:
        n_lines = sum(np.isinf(b) for b in res.betas)
        print(f"learned priors: {len(res.betas) - n_lines} of {len(res.betas)} components "
              "use their Gaussian process, the rest fell back to straight lines")  # fmt: skip
    return 0
