"""Pose files (keyframes and storyboards): parsing, validation, round trip."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bodymodel.errors import InputError
from bodymodel.poses import load_poses, parse_poses, poses_from_motion, save_poses
from bodymodel.skeleton import HINGE_NAMES, HINGES, ROOT_POS, ROOT_QUAT


def test_parse_defaults_and_units() -> None:
    doc = {
        "fps": 30,
        "poses": [
            {"frame": 0, "root_position_m": [0, 0, 0.9], "root_orientation_deg": [90, 0, 0],
             "joints_deg": {"knee_l_y": 45}},
            {"frame": 12, "joints_deg": {"elbow_r_y": -90.0}},
        ],
    }  # fmt: skip
    p = parse_poses(doc)
    assert list(p.frames) == [0, 12] and p.fps == 30
    assert list(p.has_root) == [True, False]
    assert p.hinges[0, HINGE_NAMES.index("knee_l_y")] == pytest.approx(math.pi / 4)
    assert np.count_nonzero(p.hinges[0]) == 1  # missing hinges are zero
    # yaw 90 deg about z: quaternion (cos 45, 0, 0, sin 45)
    np.testing.assert_allclose(
        p.qpos[0, ROOT_QUAT], [math.sqrt(0.5), 0, 0, math.sqrt(0.5)], atol=1e-12
    )
    with pytest.raises(InputError, match="no root_position_m"):
        p.require_root()
    with pytest.raises(InputError, match="beyond the last frame"):
        p.check_frames(12)


@pytest.mark.parametrize(
    "entry, match",
    [
        ({"frame": 0, "joints_deg": {"hip_q": 1}}, "unknown hinge 'hip_q'.*hip_l_x"),
        ({"frame": 0, "joints_deg": {"hip_l_x": "ten"}}, "expected a number"),
        ({"frame": 0, "joints_deg": {"hip_l_x": float("nan")}}, "not finite"),
        ({"frame": 1.5}, "integer"),
        ({"frame": 0, "root_position_m": [0, 1]}, "list of 3"),
        ({"frame": 0, "colour": "red"}, "unknown field"),
    ],
)
def test_bad_entries(entry: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        parse_poses({"poses": [entry]})


def test_order_and_empty() -> None:
    with pytest.raises(InputError, match="increasing"):
        parse_poses({"poses": [{"frame": 5}, {"frame": 3}]})
    with pytest.raises(InputError, match="no poses"):
        parse_poses({"poses": []})


def test_round_trip_through_file(tmp_path) -> None:
    rng = np.random.default_rng(0)
    q = np.zeros((20, 37))
    q[:, ROOT_POS] = rng.normal(size=(20, 3))
    quat = rng.normal(size=(20, 4))
    q[:, ROOT_QUAT] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    q[:, HINGES] = rng.uniform(-1, 1, size=(20, 30))
    p = poses_from_motion(q, [0, 7, 19], fps=30.0)
    path = tmp_path / "k.json"
    save_poses(path, p)
    back = load_poses(path)
    np.testing.assert_allclose(back.qpos, q[[0, 7, 19]], atol=1e-12)
    assert json.loads(path.read_text())["format"] == "hitogata-poses"


def test_not_json(tmp_path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        load_poses(bad)
    with pytest.raises(InputError, match="not found"):
        load_poses(tmp_path / "missing.json")
