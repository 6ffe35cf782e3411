"""``hitogata evaluate``: errors of an estimated motion against the truth."""

from __future__ import annotations

import argparse
import json

from hitogata.cli_util import Subparsers, add_command


def register(sub: Subparsers) -> None:
    p = add_command(
        sub,
        "evaluate",
        "compare an estimate with the truth on the frames that are not keyframes: hinge "
        "angles (deg), joint positions (mm), root, jitter, and links under 30%% visible",
        "hitogata evaluate est.npz synth_walk/truth.npz --json",
        run,
    )
    p.add_argument("estimate", help="estimated motion (.npz from hitogata estimate)")
    p.add_argument("truth", help="true motion (.npz, e.g. truth.npz from hitogata synth)")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")


def run(args: argparse.Namespace) -> int:
    from estimation import evaluate_files

    m = evaluate_files(args.estimate, args.truth)
    if args.json:
        print(json.dumps(m.to_json(), indent=1))
    else:
        print(m.table())
    return 0
