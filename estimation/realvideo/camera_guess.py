"""A camera for a video that came without a calibration, set on the floor by the body.

Without a calibration the intrinsics are guessed: square pixels, the principal point at
the image centre and a focal length of :data:`DEFAULT_FOCAL` times the image's long side
(a field of view of 53 degrees across it, between a phone's main camera, about 0.75, and
a zoomed sports shot; ``--focal`` sets it). The camera starts level at the world origin
looking along +x. The body is fitted to the keyframes through it, and then the world is
turned and lifted so that it is physical (:func:`level_on_floor`): gravity along -z
(the body's mean up direction, from the feet when they span a plane, is the world's z)
and the lowest ankle over the keyframes at its standing height above the floor z = 0.
The camera's height, pitch and roll follow from that; its heading and position across
the floor are arbitrary and stay where they were.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel.body import Body
from bodymodel.camera.pinhole import Camera, look_at_rotation
from bodymodel.errors import InputError

DEFAULT_FOCAL = 1.0
"""Guessed focal length, as a share of the image's long side (pixels per pixel)."""


def guess_camera(width: int, height: int, focal_px: float | None = None) -> Camera:
    """A level camera at the origin looking along +x (world z up).

    Args:
        width: image width (pixels).
        height: image height (pixels).
        focal_px: focal length (pixels); default ``DEFAULT_FOCAL * max(width, height)``.
    """
    f = DEFAULT_FOCAL * max(width, height) if focal_px is None else float(focal_px)
    if not f > 0:
        raise InputError(f"the focal length must be > 0 pixels, got {f}")
    rot = look_at_rotation(np.zeros(3), np.array([1.0, 0.0, 0.0]))
    return Camera(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0, rot, np.zeros(3))


def trunk_axis(points: np.ndarray) -> np.ndarray:
    """(3,) the unit mean trunk axis (hips to shoulders) of (K, 13, 3) body points."""
    from estimation.body_points import POINT_NAMES

    i = [POINT_NAMES.index(n) for n in ("shoulder_l", "shoulder_r", "hip_l", "hip_r")]
    up = (points[:, i[0]] + points[:, i[1]] - points[:, i[2]] - points[:, i[3]]).sum(0)
    return up / max(float(np.linalg.norm(up)), 1e-12)


def body_up(body: Body, qpos: np.ndarray) -> np.ndarray:
    """(3,) unit up direction of the world the poses say: the ankles' plane when the
    lowest ankles of at least three keyframes span one within 30 degrees of the trunks'
    mean axis, the trunks' mean axis otherwise.

    Args:
        body: the body.
        qpos: (K, 37) poses.
    """
    from estimation.body_points import POINT_NAMES, body_points

    p = body_points(body, qpos)
    up = trunk_axis(p)
    if len(p) >= 3:
        ankles = p[:, [POINT_NAMES.index("ankle_l"), POINT_NAMES.index("ankle_r")]]
        lowest = ankles[np.arange(len(p)), np.argmin(ankles @ up, axis=1)]
        centred = lowest - lowest.mean(0)
        _, sv, vt = np.linalg.svd(centred)
        normal = vt[2] * np.sign(vt[2] @ up)
        if sv[1] > 0.1 and normal @ up > np.cos(np.radians(30.0)):
            return normal
    return up


def level_on_floor(camera: Camera, body: Body, qpos: np.ndarray) -> tuple[Camera, np.ndarray]:
    """Turn and lift the world so that gravity is -z and the feet meet the floor.

    Args:
        camera: the camera the poses were fitted through.
        body: the body.
        qpos: (K, 37) fitted poses in that camera's world.

    Returns:
        ``(camera, qpos)`` in the new world: the same image, the body upright on z = 0.
    """
    from estimation.body_points import POINT_NAMES, body_points

    q = np.array(np.atleast_2d(qpos), dtype=np.float64)
    up = body_up(body, q)
    turn, _ = Rotation.align_vectors([[0.0, 0.0, 1.0]], [up])
    r = turn.as_matrix()
    q[:, 0:3] = q[:, 0:3] @ r.T
    q[:, 3:7] = (turn * Rotation.from_quat(q[:, 3:7], scalar_first=True)).as_quat(scalar_first=True)
    ankles = body_points(body, q)[:, [POINT_NAMES.index("ankle_l"), POINT_NAMES.index("ankle_r")]]
    lift = body.geometry.ankle_height - ankles[..., 2].min()
    q[:, 2] += lift
    cam = replace(camera, rotation=r @ camera.rotation,
                  position=r @ camera.position + [0.0, 0.0, lift])  # fmt: skip
    return cam, q
