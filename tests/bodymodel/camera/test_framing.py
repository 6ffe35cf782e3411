"""Framing: cameras that follow the pelvis, the default camera that frames a root path."""

from __future__ import annotations

import numpy as np

from bodymodel.camera.framing import default_camera, default_orbit, follow_cameras
from bodymodel.camera.pinhole import Camera


def test_follow_keeps_pelvis_column() -> None:
    t = np.linspace(0.0, 2.0, 21)
    root = np.column_stack([1.2 * t, 0.3 * t, 0.95 + 0.02 * np.sin(6 * t)])
    cam0 = Camera.orbit(90.0, 10.0, 4.0, root[0])
    cams = follow_cameras(cam0, root)
    uv = np.array([c.project(r)[0] for c, r in zip(cams, root)])
    # horizontal motion is followed, the small vertical bob is not
    np.testing.assert_allclose(uv[:, 0], uv[0, 0], atol=1e-9)
    assert np.ptp(uv[:, 1]) > 0.5
    np.testing.assert_allclose(cams[-1].position - cams[0].position, [2.4, 0.6, 0.0], atol=1e-12)


def test_default_camera_frames_the_path() -> None:
    root = np.column_stack([np.linspace(0, 3, 30), np.zeros(30), np.full(30, 0.95)])
    cam = default_camera(root, 320, 240)
    for r in root[[0, -1]]:
        for p in (r + np.array([0, 0, 0.85]), np.array([r[0], r[1], 0.0])):  # head top, feet
            uv, z = cam.project(p)
            assert z > 0 and 0 <= uv[0] <= 319 and 0 <= uv[1] <= 239


def test_default_camera_overrides_match_orbit() -> None:
    root = np.column_stack([np.linspace(0, 3, 30), np.zeros(30), np.full(30, 0.95)])
    cam = default_camera(root, 320, 240, 50.0, azimuth=90.0, lookat=(1.0, 0.0, 0.9))
    auto = default_orbit(root, 50.0)
    ref = Camera.orbit(90.0, auto["elevation"], auto["distance"], (1.0, 0.0, 0.9), 320, 240, 50.0)
    np.testing.assert_array_equal(cam.position, ref.position)
    np.testing.assert_array_equal(cam.rotation, ref.rotation)
