"""Synthetic test videos: files, truth, keyframe noise, a texture that shows twists."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from bodymodel.camera.pinhole import Camera
from bodymodel.formats.motion_files import load_motion_npz
from bodymodel.poses import load_poses
from bodymodel.video import VideoReader
from estimation.synthetic.synth import (
    LIGHTINGS,
    keyframe_numbers,
    link_texture,
    noisy_keyframes,
    synthesise,
    synthetic_walk,
    textured_model,
)


def test_flat_lighting_is_ambient_only() -> None:
    from bodymodel.body import get_body
    from bodymodel.camera.framing import default_camera
    from bodymodel.errors import InputError

    body, cam = get_body(), default_camera(np.zeros(3))
    lit, flat, distant = (textured_model(body, cam, name) for name in LIGHTINGS)
    spot, directional = mujoco.mjtLightType.mjLIGHT_SPOT, mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    assert np.all(lit.light_type == spot) and np.all(distant.light_type == directional)
    assert np.array_equal(distant.light_diffuse, lit.light_diffuse)
    assert lit.light_diffuse.max() > 0.3 and lit.vis.headlight.diffuse.max() > 0.3
    # flat: no light depends on a surface's normal, the headlight's ambient does the rest
    for arr in (flat.light_diffuse, flat.light_specular, flat.light_ambient,
                flat.vis.headlight.diffuse, flat.vis.headlight.specular):  # fmt: skip
        assert np.all(arr == 0.0)
    assert np.allclose(flat.vis.headlight.ambient, 0.9)
    with pytest.raises(InputError, match="lighting must be one of"):
        textured_model(body, cam, "dim")


def test_texture_is_not_rotationally_symmetric() -> None:
    tex = link_texture("thigh_l", 16).reshape(6, 16, 16, 3).astype(float)
    means = tex.mean(axis=(1, 2, 3))
    # the four side faces (+-x, +-y) differ, so a quarter turn changes the image
    assert np.ptp(means[:4]) > 50


def test_keyframe_numbers_and_noise() -> None:
    assert list(keyframe_numbers(31, 15)) == [0, 15, 30]
    assert list(keyframe_numbers(33, 15)) == [0, 15, 30, 32]
    m = synthetic_walk(400)
    frames = np.arange(0, 400, 2)
    p = noisy_keyframes(m, frames, 3.0, seed=1)
    d = np.degrees(p.qpos[:, 7:] - np.asarray(m.qpos)[frames, 7:])
    assert abs(d.std() - 3.0) < 0.1
    assert np.array_equal(p.qpos[:, :3], np.asarray(m.qpos)[frames, :3])


def test_synthesise_writes_video_camera_keyframes_truth(tmp_path: Path) -> None:
    m = synthetic_walk(12)
    cam = Camera.orbit(40, 10, 3.0, (0.2, 0, 0.9), 96, 72)
    res = synthesise(m, tmp_path, every=5, noise_deg=0.0, camera=cam)
    with VideoReader(res.video) as v:
        assert (v.n_frames, v.size, v.fps) == (12, (96, 72), 30.0)
        a, b = v.frame(0), v.frame(11)
        assert np.abs(a - b).mean() > 0.002  # the body moved
    assert Camera.load(res.camera).size == (96, 72)
    poses = load_poses(res.keyframes)
    assert list(poses.frames) == [0, 5, 10, 11]
    assert np.allclose(poses.qpos[:, 7:], np.asarray(m.qpos)[[0, 5, 10, 11], 7:])
    truth = load_motion_npz(res.truth)
    assert np.allclose(truth.qpos, m.qpos)
    with np.load(res.truth) as z:
        vis = z["visibility"]
    assert vis.shape == (12, 11) and ((vis >= 0) & (vis <= 1)).all()
    assert json.loads(res.keyframes.read_text())["format"] == "hitogata-poses"


def test_synthetic_landmarks_are_the_projected_joints_spoilt_as_asked() -> None:
    from bodymodel.body import get_body
    from bodymodel.camera.pinhole import Camera
    from estimation.body_points import POINT_NAMES, BodyPoints
    from estimation.synthetic.synth import synthetic_landmarks

    body = get_body()
    cam = Camera.look_at((3.0, 0.0, 1.0), (0.0, 0.0, 0.9), width=320, height=240)
    q = np.tile(body.standing_qpos(), (200, 1))
    exact, conf = synthetic_landmarks(cam, body, q)
    knee = cam.project(BodyPoints(body)(q[0])[POINT_NAMES.index("knee_l")])[0]
    assert np.allclose(exact[:, 25], knee) and conf[0, 25] == 0.9 and np.isnan(exact[0, 0]).all()
    noisy, _ = synthetic_landmarks(cam, body, q, px=2.0, seed=3)
    assert abs(np.nanstd(noisy - exact) - 2.0) < 0.1
    swapped, _ = synthetic_landmarks(cam, body, q, swaps=0.25, seed=3)
    flipped = np.all(np.isclose(swapped[:, 11], exact[:, 12]), axis=1)
    assert 0.15 < flipped.mean() < 0.35  # about a quarter of the frames
    wild, _ = synthetic_landmarks(cam, body, q, outliers=0.1, seed=3)
    moved = np.linalg.norm(wild - exact, axis=-1) > 1e-9
    assert 0.05 < moved[:, 11:29].mean() < 0.15
