"""``hitogata import``: import and retarget mocap (BVH, ASF/AMC) onto our body."""

from __future__ import annotations

import argparse

from hitogata import options as opt
from hitogata.cli_util import Subparsers, add_command, refuse_overwrite


def register(sub: Subparsers) -> None:
    p = add_command(
        sub,
        "import",
        "import a BVH or ASF/AMC clip, retarget it onto the 30-DOF body and print the "
        "retarget quality (angle between each source bone and our segment, deg)",
        "hitogata import walk.bvh --out walk.npz\n"
        "  hitogata import 01_01.amc --asf 01.asf --fps 30 --out walk.npz\n"
        "  hitogata import rig.bvh --map my_map.json --out rig.npz   "
        "(map format: examples/name_map_example.json)",
        run,
    )
    p.add_argument("input", help="a .bvh file, or an .amc file (with --asf)")
    p.add_argument("--out", required=True, help="output motion (.npz, .csv, .bvh)")
    p.add_argument("--asf", help="ASF skeleton of an .amc file (default: the .asf beside it)")
    p.add_argument("--map", dest="name_map",
                   help="name map: a built-in name (hitogata, mixamo, mocapbank, cmu, plain) "
                        "or a JSON file (default: detected from the joint names)")  # fmt: skip
    p.add_argument("--fps", type=opt.FPS, help="resample to this frame rate (Hz)")
    p.add_argument("--source-fps", type=opt.FPS,
                   help="capture rate of an .amc file, which does not store it (default 120)")  # fmt: skip
    p.add_argument(
        "--height", type=opt.STATURE, default=1.75, help="our body's stature in m (default 1.75)"
    )
    p.add_argument("--mass", type=opt.MASS, default=70.0, help="our body's mass in kg (default 70)")
    p.add_argument(
        "--sex", choices=("male", "female"), default="male", help="de Leva column (default male)"
    )
    p.add_argument("--no-hinge-align", action="store_true",
                   help="keep the rest alignment's limb twist instead of turning upper arms "
                        "and thighs so that elbows and knees bend about their y hinge")  # fmt: skip
    p.add_argument("--force", action="store_true", help="overwrite an existing file")


def run(args: argparse.Namespace) -> int:
    from bodymodel.anthropometry import BodyParams
    from bodymodel.fileio import check_output_path
    from bodymodel.formats.motion_files import save_motion
    from bodymodel.formats.retarget import import_motion

    out = check_output_path(args.out, (".npz", ".csv", ".bvh"))
    refuse_overwrite(out, args.force)
    body = BodyParams(args.height, args.mass, args.sex)
    result = import_motion(
        args.input,
        asf=args.asf,
        name_map=args.name_map,
        fps=args.fps,
        body=body,
        source_fps=args.source_fps,
        calibrate=not args.no_hinge_align,
    )
    save_motion(out, result.motion)
    m = result.motion
    src = result.source
    print(
        f"{args.input}: {src.n_frames} frames at {src.fps:g} Hz, {len(src.names)} joints, "
        f"unit {src.unit}, name map {result.map_name}, scale {result.scale:.5g} m per unit"
    )
    print(result.quality.table())
    turns = {k: v for k, v in result.limb_turns_deg.items() if v}
    if turns:
        print("limb twist turned so elbows/knees bend about y (deg): "
              + ", ".join(f"{k} {v:+.1f}" for k, v in turns.items()))  # fmt: skip
    print(f"wrote {out}: {m.n_frames} frames at {m.fps:g} fps ({m.duration_s:.2f} s)")
    return 0
