"""The subject's stature from a calibrated camera and the floor.

One camera cannot tell a tall person far away from a short one nearby: a body scaled by
``s`` about the camera's centre projects to the same image (every length of our body is
proportional to its stature, so the same joint angles on a body ``s`` times as tall,
with its root moved to ``C + s (r - C)``, give the same pixels). The default stature
(1.75 m) therefore puts the person too far or too near, by the error of the stature.

A calibration whose world has z up and the floor at z = 0 (Pose2Sim's, Sports2D's)
settles it: the feet stand on the floor. :func:`floor_scale` finds the scale at which
the lowest ankles of the fitted keyframes (the lowest quarter of them, the frames with a
foot down) rest at the body's ankle height above z = 0 (its effect on the Pose2Sim
views: docs/benchmarks.md, "Motion from real video").
"""

from __future__ import annotations

import numpy as np

from bodymodel.body import Body
from bodymodel.camera.pinhole import Camera
from bodymodel.errors import InputError


def floor_scale(camera: Camera, body: Body, qpos: np.ndarray) -> float:
    """The scale of the body (and its distance from the camera) that puts its feet on z = 0.

    Args:
        camera: the calibrated camera the poses were fitted through (world z up).
        body: the body they were fitted with.
        qpos: (K, 37) the fitted keyframe poses.

    Returns:
        ``s``: the subject's stature is ``s`` times the body's.

    Raises:
        InputError: when the body does not stand upright in the calibration's world (its
            z is not up), or the camera is not above the floor.
    """
    from estimation.body_points import POINT_NAMES, body_points
    from estimation.realvideo.camera_guess import trunk_axis

    p = body_points(body, qpos)
    up = trunk_axis(p)
    if up[2] < np.cos(np.radians(45.0)):
        raise InputError("--height floor needs a calibration whose world has z up (the body "
                         f"leans {np.degrees(np.arccos(np.clip(up[2], -1, 1))):.0f} degrees "
                         "from its z); give the stature in metres")  # fmt: skip
    c_z = float(camera.position[2])
    if c_z <= 0.0:
        raise InputError(f"--height floor needs the camera above the floor z = 0 (it is at "
                         f"z = {c_z:.2f} m); give the stature in metres")  # fmt: skip
    lowest = p[:, [POINT_NAMES.index("ankle_l"), POINT_NAMES.index("ankle_r")], 2].min(1)
    feet = np.sort(lowest)[: max(1, len(lowest) // 4)].mean()
    # an ankle at height a moves to c_z + s (a - c_z); it should be at s * ankle_height
    denom = c_z - feet + body.geometry.ankle_height
    if not denom > 0:
        raise InputError("--height floor: the feet are above the camera; give the stature")
    return c_z / denom


def scaled_poses(camera: Camera, qpos: np.ndarray, scale: float) -> np.ndarray:
    """(K, 37) the poses of the body ``scale`` times as tall that look the same: the
    roots moved away from the camera's centre by ``scale``, the angles unchanged."""
    q = np.array(np.atleast_2d(qpos), dtype=np.float64)
    c = np.asarray(camera.position, dtype=np.float64)
    q[:, 0:3] = c + scale * (q[:, 0:3] - c)
    return q


def stature_from_floor(camera: Camera, body: Body, qpos: np.ndarray) -> tuple[float, np.ndarray]:
    """``(height_m, qpos)``: the stature that puts the feet of poses fitted with ``body``
    on z = 0 (:func:`floor_scale`) and the (K, 37) poses of that body looking the same."""
    scale = floor_scale(camera, body, qpos)
    return body.params.height_m * scale, scaled_poses(camera, qpos, scale)
