"""``hitogata import``, ``export`` and ``info``: outputs, tables, one-line errors (exit 2)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from bodymodel.formats.exports import load_motion_json
from bodymodel.formats.motion_files import load_motion
from bodymodel.skeleton import HINGE_NAMES, HINGE_QPOS
from hitogata.cli import main

DATA = Path(__file__).resolve().parents[1] / "data" / "motions"


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def walk_npz(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("walk") / "walk.npz"
    assert main(["import", str(DATA / "deepmimic_walk.bvh"), "--out", str(out)]) == 0
    return out


def test_import_prints_quality_table(tmp_path: Path, capsys) -> None:
    out = tmp_path / "m.npz"
    code, text, err = _run(capsys, "import", str(DATA / "mixamo_walk.bvh"), "--out", str(out),
                           "--fps", "60", "--height", "1.6")  # fmt: skip
    assert code == 0, err
    assert "name map mixamo" in text and "unit cm" in text
    rows = {
        line.split()[0]: line.split()[1:]
        for line in text.splitlines()
        if line.startswith(("thigh_l", "torso"))
    }
    assert float(rows["thigh_l"][0]) < 3.0 and float(rows["torso"][1]) < 10.0
    m = load_motion(out)
    assert m.fps == 60.0 and m.body.height_m == 1.6 and m.n_frames == 2 * 69 - 1


def test_import_amc_with_asf(tmp_path: Path, capsys) -> None:
    asf = tmp_path / "s.asf"
    shutil.copy(DATA / "cmu_playground.asf", asf)
    # the first 200 frames keep the test fast
    lines = (DATA / "cmu_playground.amc").read_text().splitlines()
    stop = lines.index("201")
    amc = tmp_path / "clip.amc"
    amc.write_text("\n".join(lines[:stop]) + "\n")
    out = tmp_path / "m.npz"
    code, text, err = _run(capsys, "import", str(amc), "--asf", str(asf), "--out", str(out))
    assert code == 0, err
    assert "name map cmu" in text and "200 frames at 120 Hz" in text
    assert load_motion(out).fps == 120.0


@pytest.mark.parametrize("ext", [".bvh", ".csv", ".npz", ".json", ".xml"])
def test_export_every_format(tmp_path: Path, capsys, walk_npz: Path, ext: str) -> None:
    ref = load_motion(walk_npz)
    out = tmp_path / f"walk{ext}"
    code, _, err = _run(capsys, "export", str(walk_npz), "--out", str(out))
    assert code == 0 and out.exists(), err
    if ext == ".json":
        back = load_motion_json(out)
    elif ext == ".xml":
        model = mujoco.MjModel.from_xml_path(str(out))
        assert np.allclose(model.key_qpos, ref.qpos, atol=1e-12)
        return
    else:
        back = load_motion(out)
    assert np.allclose(back.hinges, ref.hinges, atol=1e-6)
    # a second export is refused without --force
    code, _, err = _run(capsys, "export", str(walk_npz), "--out", str(out))
    assert code == 2 and "--force" in err
    assert _run(capsys, "export", str(walk_npz), "--out", str(out), "--force")[0] == 0


def test_info(capsys, walk_npz: Path) -> None:
    code, text, err = _run(capsys, "info", str(walk_npz))
    assert code == 0, err
    assert "frames      39" in text and "fps         30" in text and "duration    1.267 s" in text
    assert "male, stature 1.75 m, mass 70 kg" in text
    knee = next(line for line in text.splitlines() if line.startswith("knee_l_y"))
    lo, hi = float(knee.split()[1]), float(knee.split()[2])
    m = load_motion(walk_npz)
    k = np.rad2deg(m.hinges[:, HINGE_NAMES.index("knee_l_y")])
    assert (lo, hi) == pytest.approx((k.min(), k.max()), abs=0.01)
    assert "within their model range" in text


def test_info_flags_hinges_outside_range(tmp_path: Path, capsys, walk_npz: Path) -> None:
    m = load_motion(walk_npz)
    q = np.array(m.qpos)
    q[5, HINGE_QPOS + HINGE_NAMES.index("knee_l_y")] = np.deg2rad(170.0)  # past 150 deg
    path = tmp_path / "bent.npz"
    np.savez(path, qpos=q, fps=30.0)
    code, text, _ = _run(capsys, "info", str(path))
    assert code == 0
    assert "outside their model range: knee_l_y" in text
    assert "1 frames" in next(line for line in text.splitlines() if line.startswith("knee_l_y"))


def _one_line_error(capsys, *argv: str) -> str:
    code, _, err = _run(capsys, *argv)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    return lines[0]


def test_bad_inputs_exit_2(tmp_path: Path, capsys, walk_npz: Path) -> None:
    out = str(tmp_path / "o.npz")
    assert "file not found" in _one_line_error(
        capsys, "import", str(tmp_path / "no.bvh"), "--out", out
    )
    text = tmp_path / "notes.bvh"
    text.write_text("these are my notes\n")
    assert "not a BVH file" in _one_line_error(capsys, "import", str(text), "--out", out)
    odd = (
        (DATA / "deepmimic_walk.bvh")
        .read_text()
        .replace("Hips", "Becken")
        .replace("Spine", "Ruecken")
    )
    odd_path = tmp_path / "odd.bvh"
    odd_path.write_text(odd)
    msg = _one_line_error(capsys, "import", str(odd_path), "--out", out)
    assert "--map MAP.json" in msg and "mixamo:" in msg and "Hips" in msg
    q = np.array(load_motion(walk_npz).qpos)
    q[2, 9] = np.nan
    nan = tmp_path / "nan.npz"
    np.savez(nan, qpos=q, fps=30.0)
    assert "non-finite" in _one_line_error(
        capsys, "export", str(nan), "--out", str(tmp_path / "x.bvh")
    )
    assert "non-finite" in _one_line_error(capsys, "info", str(nan))
    short = tmp_path / "short.npz"
    np.savez(short, qpos=np.zeros((4, 35)), fps=30.0)
    assert "nq = 37" in _one_line_error(capsys, "info", str(short))
    msg = _one_line_error(capsys, "export", str(walk_npz), "--out", str(tmp_path / "x.fbx"))
    assert "unknown output extension '.fbx'" in msg and ".json" in msg
    assert "no/such/dir" in _one_line_error(
        capsys, "export", str(walk_npz), "--out", "no/such/dir/x.bvh"
    )
    bad_map = tmp_path / "map.json"
    bad_map.write_text("{not json")
    assert "not valid JSON" in _one_line_error(
        capsys, "import", str(DATA / "deepmimic_run.bvh"), "--map", str(bad_map), "--out", out
    )


def test_help_has_examples() -> None:
    for verb in ("import", "export", "info"):
        res = subprocess.run(
            [sys.executable, "-m", "hitogata", verb, "--help"], capture_output=True, text=True
        )
        assert res.returncode == 0 and "example:" in res.stdout and f"hitogata {verb}" in res.stdout
