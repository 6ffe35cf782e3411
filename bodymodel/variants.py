"""New motions from old ones: mirrored left-right, time-reversed, played faster or slower.

They turn a handful of mocap clips into more test motion that still obeys the body's
kinematics (a benchmark that estimates a mirrored clip tests motion no clip contains).

The mirror is a reflection in the body's sagittal plane, world ``y -> -y`` with
``M = diag(1, -1, 1)``. A rotation ``R`` becomes ``M R M``; for each 3-DOF joint,
``R = Rx(a) Ry(b) Rz(c)`` in the link frame, ``M Rx(a) M = Rx(-a)``, ``M Ry(b) M = Ry(b)``
and ``M Rz(c) M = Rz(-c)``, so the ``_x`` and ``_z`` hinges change sign and the ``_y``
hinges keep it, and every ``_l`` joint trades places with its ``_r`` twin. The body is
left-right symmetric (joint offsets, geoms and inertias mirror each other), so the
mirrored motion is a motion of the same body; the joint ranges of
:mod:`bodymodel.ranges` mirror the same way (right ``x``, ``z`` ranges are the negated
left ones), so a mirrored pose in range stays in range.
"""

from __future__ import annotations

import math

import numpy as np

from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES, HINGES


def _twin(hinge: str) -> str:
    joint, axis = hinge.rsplit("_", 1)
    if joint.endswith("_l"):
        joint = joint[:-2] + "_r"
    elif joint.endswith("_r"):
        joint = joint[:-2] + "_l"
    return f"{joint}_{axis}"


_MIRROR_SOURCE = np.array([HINGE_NAMES.index(_twin(h)) for h in HINGE_NAMES])
"""(30,) for each hinge, the index of the hinge whose angle it takes in the mirror."""
_MIRROR_SIGN = np.array([1.0 if h.endswith("_y") else -1.0 for h in HINGE_NAMES])
"""(30,) +1 for the flexion (``_y``) hinges, -1 for the ``_x`` and ``_z`` hinges."""


def mirror_hinges(hinges: np.ndarray) -> np.ndarray:
    """Hinge angles of the mirror pose.

    Args:
        hinges: (..., 30) hinge angles (rad) in ``HINGE_NAMES`` order.

    Returns:
        (..., 30) angles (rad): left and right joints swapped, ``_x`` and ``_z`` negated.
    """
    h = np.asarray(hinges, dtype=np.float64)
    if h.shape[-1:] != (len(HINGE_NAMES),):
        raise InputError(f"hinge angles must end in {len(HINGE_NAMES)} values, got {h.shape}")
    return h[..., _MIRROR_SOURCE] * _MIRROR_SIGN


def mirror(motion: Motion) -> Motion:
    """The motion reflected in the body's sagittal plane (world ``y -> -y``).

    The root position ``(x, y, z)`` becomes ``(x, -y, z)`` (m); the root orientation
    ``R`` becomes ``M R M``, which for a quaternion ``(w, x, y, z)`` is
    ``(w, -x, y, -z)``; hinges as :func:`mirror_hinges`. A body walking along +x
    keeps walking along +x; one turning left turns right.

    Args:
        motion: the motion, (T, 37) qpos.

    Returns:
        The mirrored motion, same rate, body and frame count. ``mirror(mirror(m))``
        equals ``m`` exactly.
    """
    if not isinstance(motion, Motion):
        raise InputError(f"mirror needs a Motion, got {type(motion).__name__}")
    q = np.array(motion.qpos)
    q[:, 1] = -q[:, 1]
    q[:, 4] = -q[:, 4]
    q[:, 6] = -q[:, 6]
    q[:, HINGES] = mirror_hinges(motion.hinges)
    return Motion(q, motion.fps, motion.body)


def reverse(motion: Motion) -> Motion:
    """The motion played backwards: frame ``i`` of the result is frame ``T - 1 - i``.

    Args:
        motion: the motion, (T, 37) qpos.

    Returns:
        The reversed motion, same rate and body; ``reverse(reverse(m))`` equals ``m``.
    """
    if not isinstance(motion, Motion):
        raise InputError(f"reverse needs a Motion, got {type(motion).__name__}")
    return Motion(motion.qpos[::-1], motion.fps, motion.body)


def retime(motion: Motion, speed: float) -> Motion:
    """The motion played ``speed`` times faster, at the same frame rate.

    Frame ``k`` of the result is the original at time ``speed * k / fps`` (s), up to the
    original's last frame, so the result has ``floor((T - 1) / speed) + 1`` frames.
    Resampled by :meth:`Motion.resample`: root position and hinge angles by cubic
    splines (not-a-knot), the root orientation by spherical linear interpolation of its
    quaternions. Where the new times fall on original frames (``speed`` an integer),
    those frames are copied exactly (to rounding).

    Args:
        motion: the motion, (T, 37) qpos at ``fps``.
        speed: playback speed factor (> 0): 2 plays twice as fast (half the frames),
            0.5 half as fast (twice the frames).

    Raises:
        InputError: when ``speed`` is not a finite positive number, or the result would
            have more than a million frames.
    """
    if not isinstance(motion, Motion):
        raise InputError(f"retime needs a Motion, got {type(motion).__name__}")
    try:
        s = float(speed)
    except (TypeError, ValueError):
        raise InputError(f"speed must be a number, got {speed!r}") from None
    if not (math.isfinite(s) and s > 0):
        raise InputError(f"speed must be a finite number > 0, got {speed}")
    n_new = math.floor((motion.n_frames - 1) / s + 1e-9) + 1
    if n_new > 1_000_000:
        raise InputError(f"speed {speed} would make {n_new} frames (at most 1000000)")
    if s == 1.0 or motion.n_frames < 2:
        return Motion(motion.qpos, motion.fps, motion.body)
    # the same frames read as a clip at speed * fps, then sampled back at fps
    faster = Motion(motion.qpos, motion.fps * s, motion.body)
    out = faster.resample(motion.fps)
    return Motion(out.qpos, motion.fps, motion.body)
