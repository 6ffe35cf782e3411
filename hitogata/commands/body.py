"""``hitogata body``: write the MJCF of a body."""

from __future__ import annotations

import argparse

from bodymodel.anthropometry import BodyParams, geometry
from bodymodel.builder import body_xml
from bodymodel.fileio import check_output_path, write_text
from hitogata import options as opt
from hitogata.cli_util import Subparsers, add_command, refuse_overwrite


def register(sub: Subparsers) -> None:
    p = add_command(sub, "body", "write the MJCF model of a body (floor, lights, 30 hinges)",
                    "hitogata body --out body.xml --height 1.62 --mass 55 --sex female", run)  # fmt: skip
    p.add_argument("--out", required=True, help="output .xml file")
    p.add_argument("--height", type=opt.STATURE, default=1.75, help="stature in m (default 1.75)")
    p.add_argument("--mass", type=opt.MASS, default=70.0, help="body mass in kg (default 70)")
    p.add_argument("--sex", choices=("male", "female"), default="male",
                   help="column of de Leva's table (default male)")  # fmt: skip
    p.add_argument("--force", action="store_true", help="overwrite an existing file")


def run(args: argparse.Namespace) -> int:

    params = BodyParams(args.height, args.mass, args.sex)
    path = check_output_path(args.out, (".xml",))
    refuse_overwrite(path, args.force)
    write_text(path, body_xml(params))
    g = geometry(params)
    print(f"wrote {path}: {params.sex}, stature {params.height_m:.3f} m, {params.mass_kg:.1f} kg, "
          f"model standing height {g.standing_height:.3f} m")  # fmt: skip
    return 0
