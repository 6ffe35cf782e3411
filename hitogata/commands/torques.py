"""``hitogata torques``: joint torques of a motion by inverse dynamics (eq 9)."""

from __future__ import annotations

import argparse

import numpy as np

from hitogata.cli_util import Subparsers, add_command, refuse_overwrite

_EXAMPLE = "hitogata torques walk.npz --out walk_torques.csv --fixed-base --check"


def register(sub: Subparsers) -> None:
    p = add_command(
        sub,
        "torques",
        "joint torques of a motion by inverse dynamics (mj_inverse or the patent's branch "
        "Newton-Euler), at frames 1 .. T-2 where the central differences hold",
        _EXAMPLE,
        run,
    )
    p.add_argument("motion", help="motion file (.npz, .csv, .bvh or .amc)")
    p.add_argument("--out", required=True, help="output .csv or .npz")
    p.add_argument("--fixed-base", action="store_true",
                   help="hold the pelvis at each recorded pose (the patent's base); default: "
                        "floating base, the root's 6 components are the residual wrench")  # fmt: skip
    p.add_argument("--method", choices=("mujoco", "newton-euler"), default="mujoco",
                   help="mj_inverse (default) or the hand-written branch Newton-Euler")  # fmt: skip
    p.add_argument("--check", action="store_true",
                   help="compute both methods and print the largest |difference|")  # fmt: skip
    p.add_argument("--force", action="store_true", help="overwrite an existing output")


def run(args: argparse.Namespace) -> int:
    from bodymodel.body import get_body
    from bodymodel.dynamics.inverse import inverse_dynamics, save_torques
    from bodymodel.errors import InputError
    from bodymodel.fileio import check_output_path, require_file
    from bodymodel.formats.motion_files import load_motion
    from bodymodel.skeleton import HINGE_DOF, JOINT_NAMES, hinge_slice

    out = check_output_path(args.out, (".csv", ".npz"))
    refuse_overwrite(out, args.force)
    motion = load_motion(require_file(args.motion))
    body = get_body(motion.body)
    torques = inverse_dynamics(body, motion, args.fixed_base, args.method)
    if not np.isfinite(torques.tau).all():
        f = int(np.argwhere(~np.isfinite(torques.tau))[0, 0])
        raise InputError(f"the torques of {args.motion} are not finite (frame {f + 1}): its "
                         "accelerations are too large for the body's dynamics")  # fmt: skip
    save_torques(out, torques)

    base = "fixed base" if args.fixed_base else "floating base"
    print(f"wrote {out}: {torques.n_frames} frames (1 .. {motion.n_frames - 2}) of "
          f"{motion.n_frames}, {base}, method {args.method}, total mass "
          f"{body.total_mass:.2f} kg")  # fmt: skip
    peak = np.abs(torques.tau).max(axis=0)
    print(f"  peak |root force|  {np.linalg.norm(torques.root_force, axis=1).max():9.2f} N")
    print(f"  peak |root moment| {np.linalg.norm(torques.root_moment, axis=1).max():9.2f} N m")
    for joint in JOINT_NAMES:
        s = hinge_slice(joint)
        x, y, z = peak[HINGE_DOF + s.start : HINGE_DOF + s.stop]
        print(f"  peak |tau| {joint:<11} x {x:8.2f}  y {y:8.2f}  z {z:8.2f} N m")
    if args.check:
        other = "newton-euler" if args.method == "mujoco" else "mujoco"
        ref = inverse_dynamics(body, motion, args.fixed_base, other)
        diff = float(np.abs(ref.tau - torques.tau).max())
        print(f"check: largest |mujoco - newton-euler| = {diff:.3e} (N m, N)")
    return 0
