"""``hitogata torques``: files written, values equal to the API, --check, bad input."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bodymodel.anthropometry import BodyParams
from bodymodel.body import get_body
from bodymodel.dynamics.inverse import csv_columns, inverse_dynamics
from bodymodel.formats.motion_files import save_motion
from bodymodel.motion import Motion
from bodymodel.skeleton import DOF_NAMES, HINGES, ROOT_QUAT
from hitogata.cli import main

PARAMS = BodyParams(1.6, 55.0, "female")


@pytest.fixture(scope="module")
def motion() -> Motion:
    fps = 30.0
    t = np.arange(25) / fps
    q = np.tile(get_body(PARAMS).standing_qpos(), (len(t), 1))
    q[:, 0] = 1.2 * t
    q[:, ROOT_QUAT] = Rotation.from_euler("z", 0.5 * t[:, None]).as_quat(scalar_first=True)
    q[:, HINGES] = 0.4 * np.sin(2 * np.pi * t[:, None] + np.arange(30) * 0.3)
    return Motion(q, fps, PARAMS)


@pytest.fixture()
def motion_file(tmp_path: Path, motion: Motion) -> Path:
    path = tmp_path / "walk.npz"
    save_motion(path, motion)
    return path


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("hitogata torques: error: ")
    return err[0]


@pytest.mark.parametrize("fixed_base", [False, True])
def test_writes_npz_and_csv_equal_to_the_api(tmp_path, motion, motion_file, fixed_base) -> None:
    extra = ["--fixed-base"] if fixed_base else []
    npz, csv = tmp_path / "t.npz", tmp_path / "t.csv"
    assert main(["torques", str(motion_file), "--out", str(npz), *extra]) == 0
    assert main(["torques", str(motion_file), "--out", str(csv), "--method", "newton-euler",
                 *extra]) == 0  # fmt: skip
    want = inverse_dynamics(get_body(PARAMS), motion, fixed_base, "mujoco")
    with np.load(npz, allow_pickle=False) as data:
        assert data["tau"].shape == (23, 36) and data["tau"].dtype == np.float64
        np.testing.assert_array_equal(data["tau"], want.tau)
        np.testing.assert_array_equal(data["frames"], np.arange(1, 24))
        assert tuple(data["dof_names"]) == DOF_NAMES
        assert bool(data["fixed_base"]) is fixed_base
        assert float(data["fps"]) == 30.0
    lines = csv.read_text().splitlines()
    header = lines[0].split(",")
    assert tuple(header) == csv_columns()
    assert header[:4] == ["frame", "time_s", "root_vx_N", "root_vy_N"]
    assert header[5] == "root_wx_Nm" and header[-1] == "knee_r_z_Nm"
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    ne = inverse_dynamics(get_body(PARAMS), motion, fixed_base, "newton-euler")
    np.testing.assert_array_equal(table[:, 0], np.arange(1, 24))
    np.testing.assert_array_equal(table[:, 1], np.arange(1, 24) / 30.0)
    np.testing.assert_array_equal(table[:, 2:], ne.tau)  # 17 digits: exact round trip


def test_summary_and_check(tmp_path, motion_file, capsys) -> None:
    out = tmp_path / "t.csv"
    assert main(["torques", str(motion_file), "--out", str(out), "--check"]) == 0
    text = capsys.readouterr().out
    assert "total mass 55.00 kg" in text and "method mujoco" in text
    assert re.search(r"peak \|tau\| shoulder_l\s+x\s+\d", text)
    diff = float(re.search(r"largest \|mujoco - newton-euler\| = (\S+)", text).group(1))
    assert 0.0 <= diff <= 1e-9


def test_refuses_to_overwrite(tmp_path, motion_file, capsys) -> None:
    out = tmp_path / "t.npz"
    assert main(["torques", str(motion_file), "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["torques", str(motion_file), "--out", str(out)]) == 2
    assert "--force" in one_error_line(capsys)
    assert main(["torques", str(motion_file), "--out", str(out), "--force"]) == 0


def _nan_motion(path: Path, motion: Motion) -> None:
    q = np.array(motion.qpos)
    q[3, 12] = np.nan
    np.savez(path, qpos=q, fps=30.0)


def _narrow_motion(path: Path, motion: Motion) -> None:
    np.savez(path, qpos=np.zeros((10, 30)), fps=30.0)


@pytest.mark.parametrize(
    "make, out_name, match",
    [
        (None, "t.npz", "file not found"),
        (_nan_motion, "t.npz", "non-finite"),
        (_narrow_motion, "t.npz", "nq = 37"),
        ("text", "t.npz", "unknown motion file type"),
        ("good", "t.txt", "unknown output extension"),
    ],
    ids=["missing", "nan", "nq-30", "input-ext", "output-ext"],
)
def test_bad_input_exits_2_with_one_line(tmp_path, motion, make, out_name, match, capsys) -> None:
    src = tmp_path / ("m.txt" if make == "text" else "m.npz")
    if callable(make):
        make(src, motion)
    elif make == "text":
        src.write_text("not a motion\n")
    elif make == "good":
        save_motion(src, motion)
    out = tmp_path / out_name
    assert main(["torques", str(src), "--out", str(out)]) == 2
    assert match in one_error_line(capsys)
    assert not out.exists()


def test_help_has_an_example_and_short_motion_fails_cleanly(tmp_path) -> None:
    run = subprocess.run([sys.executable, "-m", "hitogata", "torques", "--help"],
                         capture_output=True, text=True, check=False)  # fmt: skip
    assert run.returncode == 0
    assert "example:\n  hitogata torques " in run.stdout and "--fixed-base" in run.stdout
    short = tmp_path / "short.npz"
    save_motion(short, Motion(np.tile(get_body().standing_qpos(), (2, 1)), 30.0))
    run = subprocess.run([sys.executable, "-m", "hitogata", "torques", str(short), "--out",
                          str(tmp_path / "t.npz")], capture_output=True, text=True, check=False)  # fmt: skip
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "at least 3 frames" in run.stderr
