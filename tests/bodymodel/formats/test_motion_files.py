"""npz and csv motion files of bodymodel.formats.motion_files: round trips and validation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bodymodel.anthropometry import BodyParams
from bodymodel.errors import InputError
from bodymodel.formats.motion_files import (
    CSV_COLUMNS,
    load_motion,
    load_motion_csv,
    save_motion,
)
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES, HINGES, NQ, QPOS_NAMES, ROOT_POS, ROOT_QUAT


def _motion(n: int = 12, seed: int = 1) -> Motion:
    rng = np.random.default_rng(seed)
    q = np.zeros((n, NQ))
    q[:, ROOT_POS] = rng.normal(size=(n, 3)) * [0.5, 0.5, 0.05] + [0, 0, 0.9]
    # pitch kept inside (-90, 90) deg so that the CSV's yaw-pitch-roll is unique
    q[:, ROOT_QUAT] = Rotation.from_euler("ZYX", rng.uniform(-1.2, 1.2, size=(n, 3))).as_quat(
        scalar_first=True
    )
    q[:, HINGES] = rng.uniform(-1.0, 1.0, size=(n, 30))
    return Motion.from_qpos(q, 24.0, BodyParams(1.62, 55.0, "female"))


def test_npz_round_trip_is_exact(tmp_path: Path) -> None:
    m = _motion()
    path = tmp_path / "m.npz"
    save_motion(path, m)
    back = load_motion(path)
    assert np.array_equal(back.qpos, m.qpos) and back.fps == 24.0 and back.body == m.body
    with np.load(path) as data:
        assert tuple(data["joint_names"]) == HINGE_NAMES and tuple(data["qpos_names"]) == QPOS_NAMES
        assert str(data["format"]) == "hitogata-motion"


def test_csv_round_trip(tmp_path: Path) -> None:
    m = _motion()
    path = tmp_path / "m.csv"
    save_motion(path, m)
    lines = path.read_text().splitlines()
    assert lines[0].startswith("# hitogata-motion fps=24")
    assert tuple(lines[1].split(",")) == CSV_COLUMNS
    assert len(lines) == 2 + m.n_frames
    back = load_motion(path)
    assert back.fps == 24.0 and back.body == m.body
    assert np.allclose(back.hinges, m.hinges, atol=1e-12)
    assert np.allclose(back.root_pos, m.root_pos, atol=1e-12)
    dots = np.abs(np.einsum("ij,ij->i", back.root_quat, m.root_quat))
    assert np.all(dots > 1 - 1e-12)
    # degrees in the file
    knee = CSV_COLUMNS.index("knee_l_y_deg")
    assert float(lines[2].split(",")[knee]) == pytest.approx(
        np.rad2deg(m.hinges[0, HINGE_NAMES.index("knee_l_y")])
    )


def test_nan_in_npz(tmp_path: Path) -> None:
    q = np.array(_motion().qpos)
    q[3, 10] = np.nan
    path = tmp_path / "nan.npz"
    np.savez(path, qpos=q, fps=30.0)
    with pytest.raises(InputError, match=r"non-finite value .*frame 3"):
        load_motion(path)


def test_nq_mismatch(tmp_path: Path) -> None:
    path = tmp_path / "short.npz"
    np.savez(path, qpos=np.zeros((5, 30)), fps=30.0)
    with pytest.raises(InputError, match="nq = 37"):
        load_motion(path)


def test_npz_without_qpos_or_not_npz(tmp_path: Path) -> None:
    path = tmp_path / "other.npz"
    np.savez(path, x=np.zeros(3))
    with pytest.raises(InputError, match="lacks qpos"):
        load_motion(path)
    path.write_text("not a zip")
    with pytest.raises(InputError, match=r"not an \.npz file"):
        load_motion(path)
    path.write_bytes(b"")
    with pytest.raises(InputError, match=r"is empty \(0 bytes\)"):
        load_motion(path)
    np.savez(path, qpos=np.zeros((3, 37)), fps=np.float64(30))
    whole = path.read_bytes()
    path.write_bytes(whole[: len(whole) // 2])  # truncated: zipfile's BadZipFile
    with pytest.raises(InputError, match="damaged or truncated"):
        load_motion(path)
    np.savez(path, qpos=np.full((3, 37), "a"), fps=np.float64(30))
    with pytest.raises(InputError, match="qpos must hold numbers"):
        load_motion(path)


def test_csv_errors(tmp_path: Path) -> None:
    path = tmp_path / "m.csv"
    save_motion(path, _motion())
    text = path.read_text().splitlines()
    path.write_text("\n".join([text[0], "a,b,c", *text[2:]]))
    with pytest.raises(InputError, match="not a hitogata motion CSV"):
        load_motion_csv(path)
    row = text[3].split(",")
    row[12] = "nan"
    path.write_text("\n".join([*text[:3], ",".join(row), *text[4:]]))
    with pytest.raises(InputError, match="non-finite"):
        load_motion_csv(path)


def test_unknown_extensions(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"unknown motion file type '\.txt'"):
        load_motion(tmp_path / "m.txt")
    with pytest.raises(InputError, match=r"unknown motion file type '\.mp4'"):
        save_motion(tmp_path / "m.mp4", _motion())


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="file not found"):
        load_motion(tmp_path / "missing.npz")


def test_bvh_dispatch(tmp_path: Path) -> None:
    m = _motion()
    path = tmp_path / "m.bvh"
    save_motion(path, m)
    back = load_motion(path, body=m.body)
    assert np.allclose(back.hinges, m.hinges, atol=1e-6)
