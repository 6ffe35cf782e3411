"""Every script in examples/ runs as a user would run it and prints its result."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.py"))


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(script: Path, tmp_path: Path) -> None:
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True,
        timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip(), "an example must print what it found"


def test_torque_example_reports_agreement(tmp_path: Path) -> None:
    script = next(p for p in EXAMPLES if p.name == "torques_of_a_clip.py")
    out = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120).stdout  # fmt: skip
    line = next(ln for ln in out.splitlines() if ln.startswith("largest |mj_inverse"))
    assert float(line.split("=")[1].split()[0]) <= 1e-9
