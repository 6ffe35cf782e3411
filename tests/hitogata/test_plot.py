"""Joint-angle plots and the generic time-series plot."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest

from bodymodel.body import get_body
from bodymodel.errors import InputError
from bodymodel.formats.motion_files import save_motion
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES, HINGE_QPOS, JOINT_NAMES
from hitogata.cli import main
from hitogata.plots import joint_angle_panels, plot_time_series


def _motion() -> Motion:
    body = get_body()
    t = np.arange(45) / 30.0
    q = np.tile(body.standing_qpos(), (45, 1))
    q[:, HINGE_QPOS + HINGE_NAMES.index("knee_l_y")] = 0.5 * (1 - np.cos(2 * np.pi * t))
    q[:, HINGE_QPOS + HINGE_NAMES.index("neck_z")] = -0.3 * np.sin(2 * np.pi * t)
    return Motion(q, 30.0)


def test_panels_are_joints_in_degrees() -> None:
    m = _motion()
    panels = joint_angle_panels(m)
    assert list(panels) == list(JOINT_NAMES)
    assert all(v.shape == (45, 3) for v in panels.values())
    knee = np.rad2deg(0.5 * (1 - np.cos(2 * np.pi * m.times)))
    np.testing.assert_allclose(panels["knee_l"][:, 1], knee)
    np.testing.assert_allclose(panels["neck"][:, 2], np.rad2deg(-0.3 * np.sin(2 * np.pi * m.times)))
    assert np.abs(panels["knee_r"]).max() == 0.0


def test_plot_command_writes_a_figure(tmp_path) -> None:
    save_motion(tmp_path / "m.npz", _motion())
    out = tmp_path / "angles.png"
    assert main(["plot", str(tmp_path / "m.npz"), "--out", str(out)]) == 0
    img = iio.imread(out)
    # 2 columns x 5 rows of panels at 100 dpi
    assert img.shape[0] > 800 and img.shape[1] > 800
    rgb = img[..., :3].astype(int)
    assert (rgb.std(axis=(0, 1)) > 10).all()
    # matplotlib's first colours (blue, orange, green) draw the three hinges
    orange = (np.abs(rgb - [255, 127, 14]).sum(-1) < 60).sum()
    assert orange > 200
    # refuses to overwrite, and bad names end with one line, exit 2
    assert main(["plot", str(tmp_path / "m.npz"), "--out", str(out)]) == 2
    assert main(["plot", str(tmp_path / "m.npz"), "--out", str(tmp_path / "a.jpg")]) == 2
    assert main(["plot", str(tmp_path / "nope.npz"), "--out", str(tmp_path / "b.png")]) == 2


def test_time_series_helper(tmp_path) -> None:
    t = np.linspace(0.0, 2.0, 50)
    path = plot_time_series(tmp_path / "tau.svg", t,
                            {"hip_l": np.column_stack([np.sin(t), np.cos(t)]), "root": t**2},
                            labels={"hip_l": ["x", "y"], "root": ["z"]}, ylabel="torque (N m)",
                            columns=3)  # fmt: skip
    text = path.read_text()
    assert "torque (N m)" in text and "time (s)" in text and "hip_l" in text
    with pytest.raises(InputError, match="has 49 values"):
        plot_time_series(tmp_path / "bad.png", t, {"a": t[:-1]})
    with pytest.raises(InputError, match="unknown output extension"):
        plot_time_series(tmp_path / "bad.bmp", t, {"a": t})
