"""``hitogata synth`` with variants (--mirror, --reverse, --speed), viewpoints and
procedural motions, and its one-line errors."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest

from bodymodel.camera.pinhole import Camera
from bodymodel.fileio import load_npz
from bodymodel.formats.motion_files import save_motion
from bodymodel.variants import mirror, retime, reverse
from estimation.synthetic import LIGHTINGS, PROCEDURAL, VIEWS, synthetic_walk
from hitogata.cli import main
from hitogata.commands import synth as synth_command

SMALL = ("--width", "64", "--height", "48")


@pytest.fixture(scope="module")
def walk(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("variants") / "walk.npz"
    save_motion(path, synthetic_walk(24))
    return path


def _truth(d: Path) -> np.ndarray:
    return load_npz(d / "truth.npz")["qpos"]


def _view_angles(d: Path) -> tuple[float, float]:
    """(azimuth, elevation) in deg of the camera written to ``d``, seen from its target."""
    back = -Camera.load(d / "camera.json").rotation[:, 2]  # from the target to the camera
    return float(np.rad2deg(np.arctan2(back[1], back[0]))), float(np.rad2deg(np.arcsin(back[2])))


def test_variants_are_applied_in_order(walk: Path, tmp_path: Path) -> None:
    out = tmp_path / "s"
    args = ["synth", str(walk), "--out", str(out), "--mirror", "--reverse", "--speed", "2",
            "--frames", "8", "--every", "4", *SMALL]  # fmt: skip
    assert main(args) == 0
    expected = retime(reverse(mirror(synthetic_walk(24))), 2.0).frames(0, 8)
    np.testing.assert_allclose(_truth(out), expected.qpos, atol=1e-9)
    assert {p.name for p in out.iterdir()} >= {"video.mp4", "camera.json", "keyframes.json"}
    assert _view_angles(out) == pytest.approx(VIEWS["three-quarter"], abs=0.5)


def test_procedural_motion_from_a_view(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "p"
    args = ["synth", "procedural:spin", "--out", str(out), "--view", "side", "--elevation",
            "20", "--frames", "12", *SMALL]  # fmt: skip
    assert main(args) == 0
    assert "12 frames, 30 fps" in capsys.readouterr().out
    np.testing.assert_allclose(_truth(out), PROCEDURAL["spin"]().qpos[:12], atol=1e-12)
    assert _view_angles(out) == pytest.approx((90.0, 20.0), abs=0.5)


def test_procedural_motions_are_made_at_the_given_rate(tmp_path: Path) -> None:
    out = tmp_path / "k"
    args = ["synth", "procedural:kick", "--out", str(out), "--fps", "15", "--frames", "6",
            "--azimuth", "-60", *SMALL]  # fmt: skip
    assert main(args) == 0
    np.testing.assert_allclose(_truth(out), PROCEDURAL["kick"](fps=15.0).qpos[:6], atol=1e-12)
    assert _view_angles(out)[0] == pytest.approx(-60.0, abs=0.5)


@pytest.mark.parametrize(
    ("view", "azimuth", "elevation", "expected"),
    [
        (None, None, None, None),
        ("front", None, None, (0.0, 5.0)),
        ("back", None, None, (180.0, 5.0)),
        ("high", None, None, (35.0, 45.0)),
        ("side", 120.0, None, (120.0, 5.0)),
        (None, None, -10.0, (35.0, -10.0)),
    ],
)
def test_view_presets_and_overrides(view: str | None, azimuth: float | None, elevation: float | None,
                                    expected: tuple[float, float] | None) -> None:  # fmt: skip
    ns = argparse.Namespace(view=view, azimuth=azimuth, elevation=elevation, camera=None)
    assert synth_command.view_angles(ns) == expected


def test_names_in_the_help_match_the_registries(capsys: pytest.CaptureFixture[str]) -> None:
    assert synth_command.PROCEDURAL_NAMES == tuple(PROCEDURAL)
    assert synth_command.VIEW_NAMES == tuple(VIEWS)
    assert synth_command.LIGHTINGS == LIGHTINGS
    with pytest.raises(SystemExit) as e:
        main(["synth", "--help"])
    assert e.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "procedural:cartwheel" in text and "--mirror" in text and "--speed F" in text
    assert "hitogata synth procedural:cartwheel --view front" in text


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--speed", "0"], "argument --speed: must be a speed factor between 0.01 and 100"),
        (["--speed", "nan"], "argument --speed: must be a speed factor"),
        (["--elevation", "95"], "argument --elevation: must be an elevation above -90 and below 90 deg"),
        (["--azimuth", "inf"], "argument --azimuth: must be an angle between -3600 and 3600 deg, got inf"),
        (["--view", "front", "--camera", "c.json"], "--camera fixes the camera"),
        (["--frames", "1"], "argument --frames: must be a frame count from 2 to"),
        (["--fps", "-3"], "argument --fps: must be a frame rate between 0.1 and 10000 fps, got -3"),
        (["--motion", "procedural:backflip"], "unknown procedural motion 'backflip'; valid names"),
        (["--motion", "procedural:jump", "--fps", "5"], "fps must be at least 10"),
    ],
)
def test_bad_input_one_line_exit_2(walk: Path, tmp_path: Path, extra: list[str], message: str,
                                   capsys: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    motion = str(walk)
    if extra[0] == "--motion":
        motion, extra = extra[1], extra[2:]
    capsys.readouterr()
    try:
        code = main(["synth", motion, "--out", str(tmp_path / "o"), *SMALL, *extra])
    except SystemExit as exc:  # an option refused as it is parsed
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "o").exists()


def test_bad_view_name_is_an_argument_error(walk: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as e:
        main(["synth", str(walk), "--out", "x", "--view", "top"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "three-quarter" in err
