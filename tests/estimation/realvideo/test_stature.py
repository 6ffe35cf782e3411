"""The stature from the floor: a scaled body looks the same; the feet say how tall."""

from __future__ import annotations

import numpy as np
import pytest

from bodymodel.anthropometry import BodyParams
from bodymodel.body import get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.errors import InputError
from estimation.body_points import BodyPoints
from estimation.realvideo.stature import floor_scale, scaled_poses


def _camera() -> Camera:
    return Camera.orbit(30, 15, 4.0, (0.0, 0.0, 0.9), 640, 480)


def _standing(body_height: float, n: int = 4) -> np.ndarray:
    """(n, 37) poses of a body of that stature, feet on z = 0, arms moving."""
    body = get_body(BodyParams(height_m=body_height))
    q = np.tile(body.standing_qpos(), (n, 1))
    q[:, 7 + 6] = np.linspace(-0.5, 0.5, n)  # shoulder_l_x
    return q


def test_a_scaled_body_projects_to_the_same_pixels() -> None:
    cam = _camera()
    q = _standing(1.75)
    s = 0.9
    a = cam.project(np.stack([BodyPoints(get_body())(x) for x in q]))[0]
    short = get_body(BodyParams(height_m=1.75 * s))
    b = cam.project(np.stack([BodyPoints(short)(x) for x in scaled_poses(cam, q, s)]))[0]
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_the_feet_on_the_floor_give_the_stature() -> None:
    """A 1.60 m person fitted with the default 1.75 m body stands too far away, feet
    below the floor; the floor scale brings back 1.60 / 1.75."""
    cam = _camera()
    truth = _standing(1.60)
    fitted = scaled_poses(cam, truth, 1.75 / 1.60)  # what a fit at 1.75 m finds
    s = floor_scale(cam, get_body(), fitted)
    assert 1.75 * s == pytest.approx(1.60, abs=1e-6)


def test_a_world_without_z_up_is_refused() -> None:
    cam = _camera()
    q = _standing(1.75)
    q[:, 3:7] = [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0]  # lying on its side
    with pytest.raises(InputError, match="z up"):
        floor_scale(cam, get_body(), q)
