"""The whole pipeline on the data shipped in the repository (``hitogata demo``).

Every step runs a ``hitogata`` verb in-process, exactly as a user would type it, so the
demo doubles as a worked example: the commands are printed as they run.
"""

from __future__ import annotations

import shlex
import time
from collections.abc import Sequence
from pathlib import Path

from bodymodel.errors import HitogataError

REPO = Path(__file__).resolve().parent.parent
DATA = REPO / "tests" / "data" / "motions"


def run_verb(argv: Sequence[str]) -> None:
    """Run one ``hitogata`` command line; raise if it fails."""
    from hitogata.cli import main

    print(f"\n$ hitogata {shlex.join(argv)}", flush=True)
    start = time.perf_counter()
    code = main(list(argv))
    if code != 0:
        raise HitogataError(f"demo step failed with exit code {code}: hitogata {shlex.join(argv)}")
    print(f"  ({time.perf_counter() - start:.1f} s)", flush=True)


def demo_steps(out: Path) -> list[list[str]]:
    """The command lines of the demo, writing under ``out``."""
    walk = DATA / "deepmimic_walk.bvh"
    o = lambda name: str(out / name)  # noqa: E731
    return [
        # 1. the body and a real motion on it
        ["body", "--out", o("body.xml"), "--force"],
        ["import", str(walk), "--out", o("walk.npz"), "--force"],
        ["info", o("walk.npz")],
        # 2. joint torques, both ways and cross-checked
        ["torques", o("walk.npz"), "--out", o("torques.csv"), "--check", "--force"],
        [
            "torques",
            o("walk.npz"),
            "--out",
            o("torques_fixed.npz"),
            "--fixed-base",
            "--method",
            "newton-euler",
            "--force",
        ],
    ]


def run_demo(out: Path) -> None:
    """Run every demo step, writing under ``out`` (created if needed)."""
    if not DATA.is_dir():
        raise HitogataError(f"demo data not found at {DATA}; run the demo from a clone of the repo")
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    for argv in demo_steps(out):
        run_verb(argv)
    from hitogata.demo_figures import torque_figure

    torque_figure(out / "torques.csv", out / "torques.png")
    print(f"\nwrote {out / 'torques.png'}")
    print(f"\ndemo finished in {time.perf_counter() - start:.0f} s; outputs in {out}/")
