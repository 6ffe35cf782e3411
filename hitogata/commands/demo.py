"""``hitogata demo``: the whole pipeline on the sample data shipped in the repo."""

from __future__ import annotations

import argparse
from pathlib import Path

from bodymodel.errors import InputError
from hitogata.cli_util import Subparsers, add_command


def register(sub: Subparsers) -> None:
    p = add_command(sub, "demo", "run the whole pipeline on the bundled sample data",
                    "hitogata demo --out demo_out", run)  # fmt: skip
    p.add_argument("--out", default="demo_out", help="output folder (default demo_out)")


def run(args: argparse.Namespace) -> int:
    from hitogata.demo import run_demo

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out} exists and is not a folder; give a folder for the demo")
    run_demo(out)
    return 0
