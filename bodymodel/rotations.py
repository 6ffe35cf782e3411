"""Every rotation helper of hitogata, once.

Conventions: quaternions are ``(w, x, y, z)`` (MuJoCo's order, scalar first); rotation
matrices act on column vectors, their columns are the rotated frame's axes in the outer
frame; a 3-DOF joint turns ``Rx(a) Ry(b) Rz(c)`` about its link's own axes in that order
(the hinges ``<joint>_x``, ``_y``, ``_z``, :mod:`bodymodel.skeleton`). Angles are radians
unless a name says ``deg``.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial.transform import Rotation


def unit(v: np.ndarray) -> np.ndarray:
    """(..., 3) vectors scaled to unit length (vectors shorter than 1e-12 are kept)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def skew(v: np.ndarray) -> np.ndarray:
    """(3, 3) cross-product matrix S of a (3,) vector: S x = v x x; row-wise, a @ S = a x v."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices of (..., 4) unit quaternions (w, x, y, z)."""
    return Rotation.from_quat(np.asarray(quat, float), scalar_first=True).as_matrix()


def hinge_matrices(angles: np.ndarray) -> np.ndarray:
    """(F, 3, 3) ``Rx(a) Ry(b) Rz(c)`` of (F, 3) angles ``(a, b, c)`` of one 3-DOF joint."""
    a, b, c = angles[:, 0], angles[:, 1], angles[:, 2]
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    r = np.empty((len(angles), 3, 3))
    r[:, 0, 0] = cb * cc
    r[:, 0, 1] = -cb * sc
    r[:, 0, 2] = sb
    r[:, 1, 0] = ca * sc + sa * sb * cc
    r[:, 1, 1] = ca * cc - sa * sb * sc
    r[:, 1, 2] = -sa * cb
    r[:, 2, 0] = sa * sc - ca * sb * cc
    r[:, 2, 1] = sa * cc + ca * sb * sc
    r[:, 2, 2] = ca * cb
    return r


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles (rad) wrapped to [-pi, pi)."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def angle_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``|a - b|`` of angles (rad) the short way round, in [0, pi].

    Exactly ``|a - b|`` wherever that is at most pi, so that scores of estimates that
    stay within half a turn of the truth are unchanged by the wrapping.
    """
    d = np.abs(np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)) % (2.0 * np.pi)
    return np.minimum(d, 2.0 * np.pi - d)


def min_rotation(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(..., 3, 3) minimal rotations taking unit vectors ``u`` onto ``v`` (..., 3)."""
    u, v = np.broadcast_arrays(unit(np.asarray(u, float)), unit(np.asarray(v, float)))
    axis = np.cross(u, v)
    s = np.linalg.norm(axis, axis=-1)
    c = np.einsum("...i,...i->...", u, v)
    angle = np.arctan2(s, c)
    # opposite vectors: any axis perpendicular to u
    perp = np.cross(u, np.array([1.0, 0.0, 0.0]))
    perp = np.where(
        np.linalg.norm(perp, axis=-1, keepdims=True) < 1e-6, np.cross(u, [0.0, 1.0, 0.0]), perp
    )
    axis = np.where((s < 1e-12)[..., None], perp, axis)
    rotvec = unit(axis) * angle[..., None]
    shape = rotvec.shape[:-1]
    return Rotation.from_rotvec(rotvec.reshape(-1, 3)).as_matrix().reshape(*shape, 3, 3)


def angle_between_deg(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(...,) angle between vectors (..., 3) in deg (atan2: accurate near 0 and 180)."""
    cross = np.linalg.norm(np.cross(u, v), axis=-1)
    return np.degrees(np.arctan2(cross, np.einsum("...i,...i->...", u, v)))


def euler_xyz(r: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """(T, 3) angles (rad) with ``r = Rx(a) Ry(b) Rz(c)``, the branch nearer ``centre``.

    Args:
        r: (T, 3, 3) rotations.
        centre: (3,) centre of the joint's range (rad), which picks between the two
            solutions ``(a, b, c)`` and ``(a + pi, pi - b, c + pi)`` per frame.

    Returns:
        (T, 3) angles, unwrapped over time and shifted by whole turns towards ``centre``.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gimbal lock: the rotation stays exact
        e1 = Rotation.from_matrix(r).as_euler("XYZ")
    e2 = wrap_angle(np.column_stack([e1[:, 0] + np.pi, np.pi - e1[:, 1], e1[:, 2] + np.pi]))
    cost1 = np.abs(wrap_angle(e1 - centre)).sum(axis=1)
    cost2 = np.abs(wrap_angle(e2 - centre)).sum(axis=1)
    e = np.where((cost2 < cost1)[:, None], e2, e1)
    e = np.unwrap(e, axis=0)
    turns = np.round((np.median(e, axis=0) - centre) / (2.0 * np.pi))
    return e - 2.0 * np.pi * turns


def yaw_pitch_roll(quat: np.ndarray, degrees: bool = False) -> np.ndarray:
    """(T, 3) intrinsic z-y'-x'' angles (yaw, pitch, roll) of (T, 4) quaternions."""
    return Rotation.from_quat(quat, scalar_first=True).as_euler("ZYX", degrees=degrees)


def continuous_quaternions(quat: np.ndarray, positive_first: bool = True) -> np.ndarray:
    """(F, 4) the same rotations with signs chosen so that neighbours lie on one hemisphere.

    A quaternion and its negative are one rotation; keeping consecutive frames on the same
    side makes every difference between them take the short way, through any number of
    turns (one global sign would flip wherever ``w`` crosses zero, twice per turn). With
    ``positive_first`` the first frame's ``w`` is made >= 0.
    """
    q = np.array(quat, dtype=np.float64, copy=True)
    if len(q) > 1:
        flips = np.einsum("ij,ij->i", q[1:], q[:-1]) < 0
        sign = np.cumprod(np.where(flips, -1.0, 1.0))
        q[1:] *= sign[:, None]
    if positive_first and len(q) and q[0, 0] < 0:
        q *= -1.0
    return q
