"""The terms of the objective (eqs 13-15): joint torques and luminance differences.

For the link at level k (METHOD.md "The objective")::

    minimise  alpha_k tau_k / tau_k(start) + beta_k D_k / D_k(start) + priors

- ``tau_k`` (eq. 13): the sum over the valid frames 1 .. F-2 of the squared norm of the
  torque of link k's joint, from inverse dynamics of the spline motion
  (:func:`bodymodel.dynamics.inverse.inverse_dynamics_states`), floating base by default (the
  pelvis' "torque" is then the residual wrench), the patent's fixed base as an option
  (the pelvis then has no torque term).
- ``D_k`` (eq. 14), two forms, both evaluated on points sampled on the link's surface
  (and its subtree's: they move with it), projected with the camera, z-tested against
  the cached depth of the current estimate (:mod:`estimation.refine.occlusion`):

  * ``region`` (the patent's): ``m_f`` = the mean luminance over the link's visible
    samples in frame f (the sum of luminance over its visible region, per unit area),
    residual ``m_f - m_{f-1}``.
  * ``pixel`` (brightness constancy): each visible surface point carries its intensity
    from a reference frame to frame f with the link; the residual is the intensity
    difference. The reference is the previous frame (the literal per-pixel reading of
    eq. 14) or the bracketing keyframes (a template; METHOD.md's trial found it far more
    discriminating), or both.

- Both terms are divided by their value at the start of the link's solve, so that
  ``alpha`` and ``beta`` are the shares the two terms have at the spline estimate and
  both matter whatever the units (N^2 m^2 against squared luminance).
- A link that is mostly hidden loses luminance weight: each residual of a link in frame
  f is multiplied by that link's visible fraction in f, so where nothing is seen the
  torque term (and the prior towards the spline) carries the motion.
"""

from __future__ import annotations

import numpy as np

from bodymodel.body import Body
from bodymodel.dynamics.differences import central_differences
from bodymodel.dynamics.inverse import LINK_DOFS, inverse_dynamics_states

LUMINANCE_FORMS = ("region", "pixel")
REFERENCES = ("keyframe", "previous", "both")


def joint_torques(body: Body, qpos: np.ndarray, fps: float, fixed_base: bool = False) -> np.ndarray:
    """(F-2, 36) generalised forces at frames 1 .. F-2 of poses (F, 37) (eqs 9, 11-12)."""
    d = central_differences(qpos, fps)
    return inverse_dynamics_states(body, d.qpos, d.qvel, d.qacc, fixed_base, method="newton-euler")


def link_torque(tau: np.ndarray, link: int) -> np.ndarray:
    """(F-2, n) the components of link ``link``'s joint (6 for the pelvis, 3 otherwise)."""
    return tau[:, LINK_DOFS[link]]


def tau_k(body: Body, qpos: np.ndarray, fps: float, link: int, fixed_base: bool = False) -> float:
    """Eq. 13: sum over frames 1 .. F-2 of the squared torque norm of a link's joint."""
    if fixed_base and link == 0:
        return 0.0
    return float((link_torque(joint_torques(body, qpos, fps, fixed_base), link) ** 2).sum())


def region_means(values: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """(F,) mean luminance of the visible samples per frame (0 where none is visible).

    Args:
        values: (F, N) luminance at each sample's pixel.
        visible: (F, N) bool.
    """
    n = visible.sum(1)
    return np.where(n > 0, (values * visible).sum(1) / np.maximum(n, 1), 0.0)


def region_residuals(values: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """(F-1,) eq. 14's ``m_f - m_{f-1}`` with m the region mean (see :func:`region_means`)."""
    m = region_means(values, visible)
    return np.diff(m)


def d_k_region(values: np.ndarray, visible: np.ndarray) -> float:
    """Eq. 14, the patent's region form: sum over f of (m_f - m_{f-1})^2."""
    return float((region_residuals(values, visible) ** 2).sum())


def d_k_pixel(
    values: np.ndarray, visible: np.ndarray, ref_values: np.ndarray, ref_visible: np.ndarray
) -> float:
    """Eq. 14, per pixel: the squared intensity change of surface points seen in both frames.

    Args:
        values: (F, N) luminance at each sample's pixel in frame f.
        visible: (F, N) bool, visible in frame f.
        ref_values: (F, N) luminance of the same samples in their reference frame.
        ref_visible: (F, N) bool, visible in the reference frame.
    """
    both = visible & ref_visible
    return float((((values - ref_values) * both) ** 2).sum())


def reference_frames(
    n_frames: int, key_frames: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The two keyframes that bracket each frame and their weights.

    Returns:
        ``(before, after, w_after)``: (F,) int keyframe numbers and (F,) weight of the
        later one (the earlier weighs ``1 - w_after``).
    """
    keys = np.asarray(key_frames)
    f = np.arange(n_frames)
    i = np.clip(np.searchsorted(keys, f, side="right") - 1, 0, len(keys) - 2)
    a, b = keys[i], keys[i + 1]
    w = np.clip((f - a) / np.maximum(b - a, 1), 0.0, 1.0)
    return a, b, w


def robust_residuals(r: np.ndarray, c: float) -> np.ndarray:
    """Residuals whose squares are the pseudo-Huber loss of ``r`` at scale ``c``.

    ``rho(r)^2 = 2 c^2 (sqrt(1 + (r/c)^2) - 1)``: ``r^2`` for ``|r| << c``, growing as
    ``2 c |r|`` beyond, so a luminance sample that lands on another surface (a template
    lifted at a noisy keyframe pose, an occluder the cache misses) pulls like a
    distance, not like its square.
    """
    u = r / c
    return np.sign(r) * c * np.sqrt(2.0 * (np.sqrt(1.0 + u * u) - 1.0))


def robust_slope(r: np.ndarray, c: float) -> np.ndarray:
    """d rho / d r of :func:`robust_residuals` (1 at 0)."""
    u = r / c
    s = np.sqrt(1.0 + u * u)
    rho = np.sqrt(2.0 * (s - 1.0))  # rho / c, >= 0
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.abs(u) / (rho * s)
    return np.where(rho > 1e-6, out, 1.0)
