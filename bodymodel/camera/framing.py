"""Cameras that frame a motion: the default three-quarter orbit, and cameras that follow.

The world is the body's (x forward, y to the body's left, z up, metres); a motion's
root path is its (T, 3) pelvis positions.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bodymodel.camera.pinhole import Camera


def follow_cameras(camera: Camera, root_pos: Any) -> list[Camera]:
    """Cameras that follow the pelvis: moved with its horizontal path from frame 0.

    Args:
        camera: the camera at frame 0.
        root_pos: (T, 3) root positions (m); only x and y are followed, so the camera
            does not bob with the body.

    Returns:
        T cameras, the same orientation, centre displaced by ``root_xy(t) - root_xy(0)``.
    """
    r = np.asarray(root_pos, dtype=np.float64).reshape(-1, 3)
    offsets = np.zeros_like(r)
    offsets[:, :2] = r[:, :2] - r[0, :2]
    return [camera.translated(o) for o in offsets]


def default_orbit(root_pos: Any, fovy_deg: float = 45.0) -> dict[str, Any]:
    """Orbit parameters of a three-quarter front-left view that frames a root path.

    Args:
        root_pos: (T, 3) root positions (m).
        fovy_deg: vertical field of view (deg).

    Returns:
        ``azimuth`` (deg), ``elevation`` (deg), ``distance`` (m) and ``lookat`` ((3,), m)
        for :meth:`Camera.orbit`.
    """
    r = np.asarray(root_pos, dtype=np.float64).reshape(-1, 3)
    lo, hi = r[:, :2].min(0), r[:, :2].max(0)
    lookat = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.85])
    # a 2.2 m tall box around the body plus its path must fit the vertical field of view
    need = max(2.2, float(np.linalg.norm(hi - lo)) + 1.0)
    distance = 0.5 * need / math.tan(math.radians(fovy_deg) / 2) + 0.5
    return {"azimuth": 35.0, "elevation": 12.0, "distance": distance, "lookat": lookat}


def default_camera(
    root_pos: Any,
    width: int = 640,
    height: int = 480,
    fovy_deg: float = 45.0,
    *,
    azimuth: float | None = None,
    elevation: float | None = None,
    distance: float | None = None,
    lookat: Any = None,
) -> Camera:
    """The camera of :func:`default_orbit` at the given image size (pixels).

    ``azimuth`` (deg), ``elevation`` (deg), ``distance`` (m) and ``lookat`` ((3,), m),
    where given, replace the default orbit's (see :meth:`Camera.orbit`).
    """
    o = default_orbit(root_pos, fovy_deg)
    given = {"azimuth": azimuth, "elevation": elevation, "distance": distance, "lookat": lookat}
    o.update({k: v for k, v in given.items() if v is not None})
    return Camera.orbit(
        o["azimuth"], o["elevation"], o["distance"], o["lookat"], width, height, fovy_deg
    )
