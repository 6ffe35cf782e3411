"""``hitogata ica fit|plot|edit|isolate`` and ``hitogata interpolate``."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bodymodel.anthropometry import BodyParams
from bodymodel.formats.motion_files import load_motion, save_motion
from bodymodel.motion import Motion
from bodymodel.poses import poses_from_motion, save_poses
from hitogata.cli import main
from ica.editing import Gain, edit_motion, isolate
from ica.model import MotionICA


def _load_synthetic():
    # the generator lives beside the ICA tests; tests/ has no __init__.py
    path = Path(__file__).resolve().parents[1] / "ica" / "ica_synthetic.py"
    spec = importlib.util.spec_from_file_location("ica_synthetic", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.synthetic_walk


synthetic_walk = _load_synthetic()


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("ica_cli")
    w = synthetic_walk(240, seed=11)
    paths = {"walk": d / "walk.npz", "ica": d / "ica.npz", "sb": d / "sb.json", "dir": d}
    save_motion(paths["walk"], w)
    save_poses(paths["sb"], poses_from_motion(w.qpos, np.arange(0, 240, 10), 30))
    assert main(["ica", "fit", str(paths["walk"]), "--out", str(paths["ica"])]) == 0
    return paths


def one_error_line(capsys, argv: list[str], match: str) -> None:
    try:
        code = main(argv)
    except SystemExit as exc:  # an option refused as it is parsed
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0], err


def test_fit_prints_variance_and_count(files, capsys) -> None:
    out = files["dir"] / "ica5.npz"
    assert main(["ica", "fit", str(files["walk"]), "--out", str(out), "--components", "5",
                 "--fun", "cube", "--seed", "4"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    ica = MotionICA.load(out)
    assert ica.n_components == 5 and ica.fun == "cube" and ica.seed == 4
    assert "5 components" in text
    for k, v in enumerate(ica.variance_explained, start=1):
        assert f"{100 * v:7.2f}%" in text.splitlines()[k]
    # the same fit in Python
    ref = MotionICA.fit(load_motion(files["walk"]), n_components=5, fun="cube", seed=4)
    np.testing.assert_array_equal(ica.basis, ref.basis)
    one_error_line(capsys, ["ica", "fit", str(files["walk"]), "--out", str(out)], "--force")


def test_edit_and_isolate_match_the_library(files) -> None:
    d = files["dir"]
    w = load_motion(files["walk"])
    ica = MotionICA.load(files["ica"])
    assert main(["ica", "edit", str(files["walk"]), "--ica", str(files["ica"]), "--gain", "2=1.5",
                 "--gain", "1=2@30:90:10", "--out", str(d / "e.npz")]) == 0  # fmt: skip
    ref = edit_motion(ica, w, [Gain(2, 1.5), Gain(1, 2.0, 30, 90, 10)])
    np.testing.assert_allclose(load_motion(d / "e.npz").qpos, ref.qpos, atol=1e-12)
    assert main(["ica", "isolate", str(files["walk"]), "--ica", str(files["ica"]),
                 "--component", "1", "--out", str(d / "i.csv")]) == 0  # fmt: skip
    ref = isolate(ica, w, 1)
    np.testing.assert_allclose(load_motion(d / "i.csv").hinges, ref.hinges, atol=1e-9)


def test_plot_writes_a_png(files) -> None:
    out = files["dir"] / "fig3.png"
    assert main(["ica", "plot", str(files["ica"]), str(files["walk"]), "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000


@pytest.mark.parametrize("mode", ["subspace", "exact", "joint"])
def test_interpolate_modes(files, capsys, mode: str) -> None:
    out = files["dir"] / f"m_{mode}.npz"
    assert main(["interpolate", str(files["sb"]), "--ica", str(files["ica"]), "--mode", mode,
                 "--out", str(out)]) == 0  # fmt: skip
    m = load_motion(out)
    w = load_motion(files["walk"])
    assert m.n_frames == 231 and m.fps == 30
    err_key = np.abs(m.hinges[::10] - w.hinges[:231:10]).max()
    if mode == "subspace":
        assert err_key > 1e-4 and "projection error" in capsys.readouterr().out
    else:
        assert err_key < 1e-10


def test_bad_inputs_one_line_exit_2(files, capsys, tmp_path) -> None:
    walk, ica = str(files["walk"]), str(files["ica"])
    out = str(tmp_path / "x.npz")
    one_error_line(capsys, ["ica", "fit", walk, "--out", out, "--variance", "0"], "above 0 and up to 1")
    one_error_line(capsys, ["ica", "fit", walk, "--out", out, "--variance", "1.2"], "above 0 and up to 1")
    one_error_line(
        capsys, ["ica", "fit", walk, "--out", out, "--components", "31"], "more than the 30"
    )
    short = tmp_path / "short.npz"
    save_motion(short, synthetic_walk(20))
    one_error_line(capsys, ["ica", "fit", str(short), "--out", out], "fewer than the 30 signals")
    nan = tmp_path / "nan.npz"
    q = np.array(synthetic_walk(60).qpos)
    q[5, 12] = np.nan
    np.savez(nan, qpos=q, fps=30.0)
    one_error_line(capsys, ["ica", "fit", str(nan), "--out", out], "non-finite")
    other = tmp_path / "other.npz"
    save_motion(other, Motion(load_motion(walk).qpos, 30.0, BodyParams(1.6, 55.0, "female")))
    one_error_line(
        capsys,
        ["ica", "edit", str(other), "--ica", ica, "--gain", "1=2", "--out", out],
        "another body",
    )
    one_error_line(
        capsys,
        ["ica", "isolate", walk, "--ica", ica, "--component", "99", "--out", out],
        "out of range",
    )
    one_error_line(
        capsys, ["ica", "edit", walk, "--ica", ica, "--gain", "0=2", "--out", out], "out of range"
    )
    one_error_line(
        capsys, ["ica", "edit", walk, "--ica", ica, "--gain", "1=abc", "--out", out], "not a number"
    )
    one_error_line(capsys, ["ica", "plot", walk, "--out", str(tmp_path / "f.png")], "lacks")
    one_error_line(capsys, ["interpolate", str(files["sb"]), "--out", out], "needs --ica")
    bad_sb = tmp_path / "bad.json"
    bad_sb.write_text(json.dumps({"poses": [{"frame": 0, "joints_deg": {"knee": 3}}]}))
    one_error_line(
        capsys, ["interpolate", str(bad_sb), "--ica", ica, "--out", out], "unknown hinge"
    )
    one_error_line(capsys, ["ica", "fit", str(tmp_path / "missing.npz"), "--out", out], "not found")


def test_help_has_examples() -> None:
    for argv in (
        ["ica", "fit"],
        ["ica", "plot"],
        ["ica", "edit"],
        ["ica", "isolate"],
        ["interpolate"],
    ):
        r = subprocess.run([sys.executable, "-m", "hitogata", *argv, "--help"],
                           capture_output=True, text=True, check=False)  # fmt: skip
        assert r.returncode == 0 and "example:\n  hitogata " + argv[0] in r.stdout


def test_fit_on_several_motions_reports_between_share(files, capsys) -> None:
    d = files["dir"]
    other = d / "walk2.npz"
    save_motion(other, synthetic_walk(200, seed=11, style=0.3))
    out = d / "two.npz"
    assert main(["ica", "fit", str(files["walk"]), str(other), "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "between motions" in lines[0]
    ica = MotionICA.load(out)
    assert ica.train_lengths.tolist() == [240, 200]
    shares = [float(line.split()[-1].rstrip("%")) for line in lines[1 : 1 + ica.n_components]]
    # the posture shift lives in (nearly) one component
    assert max(shares) > 50.0
