"""JSON and MJCF-keyframe exports."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from bodymodel.anthropometry import BodyParams
from bodymodel.body import get_body
from bodymodel.errors import InputError
from bodymodel.formats.exports import load_motion_json, save_motion_json, save_motion_mjcf
from bodymodel.formats.retarget import import_motion
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES

DATA = Path(__file__).resolve().parents[2] / "data" / "motions"


@pytest.fixture(scope="module")
def motion() -> Motion:
    m = import_motion(DATA / "deepmimic_run.bvh", body=BodyParams(1.62, 55.0, "female")).motion
    return m


def test_json_structure_and_round_trip(tmp_path: Path, motion: Motion) -> None:
    path = tmp_path / "m.json"
    save_motion_json(path, motion)
    data = json.loads(path.read_text())
    assert data["format"] == "hitogata-motion-json" and data["angle_unit"] == "deg"
    assert data["n_frames"] == motion.n_frames == len(data["frames"])
    assert data["body"] == {"height_m": 1.62, "mass_kg": 55.0, "sex": "female"}
    assert data["hinge_names"] == list(HINGE_NAMES)
    f3 = data["frames"][3]
    assert f3["time_s"] == pytest.approx(3 / motion.fps)
    knee = HINGE_NAMES.index("knee_l_y")
    assert f3["hinges_deg"][knee] == pytest.approx(np.rad2deg(motion.hinges[3, knee]))
    assert f3["root_quat_wxyz"] == pytest.approx(list(motion.root_quat[3]))
    back = load_motion_json(path)
    assert np.allclose(back.qpos, motion.qpos, atol=1e-12, rtol=0)
    assert back.fps == motion.fps and back.body == motion.body


def test_json_rejects_other_files(tmp_path: Path) -> None:
    path = tmp_path / "x.json"
    path.write_text('{"format": "something else"}')
    with pytest.raises(InputError, match="not a hitogata JSON motion"):
        load_motion_json(path)


def test_mjcf_keyframes_load_with_the_body(tmp_path: Path, motion: Motion) -> None:
    path = tmp_path / "keys.xml"
    save_motion_mjcf(path, motion)
    model = mujoco.MjModel.from_xml_path(str(path))
    body = get_body(motion.body)
    assert model.nq == body.model.nq and model.nbody == body.model.nbody
    assert np.allclose(model.body_pos, body.model.body_pos, atol=1e-5)  # the same subject
    assert model.nkey == motion.n_frames
    assert np.allclose(model.key_qpos, motion.qpos, atol=1e-12, rtol=0)
    assert np.allclose(model.key_time, motion.times, atol=1e-12)
    # a key poses the body as forward kinematics of the motion does
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 7)
    mujoco.mj_kinematics(model, data)
    ref = mujoco.MjData(body.model)
    ref.qpos[:] = motion.qpos[7]
    mujoco.mj_kinematics(body.model, ref)
    assert np.allclose(data.xpos, ref.xpos, atol=1e-5)
