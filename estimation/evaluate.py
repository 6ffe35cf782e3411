"""Metrics of an estimated motion against the truth (``hitogata evaluate``).

All errors are over the frames that are not keyframes (a keyframe is given, not
estimated):

- ``hinge_deg``: mean absolute hinge-angle error (deg) over the 30 hinges;
- ``mpjpe_mm``: mean per-joint position error of the 11 joint centres (mm);
- ``root_mm``: mean root position error (mm); ``root_deg``: mean root orientation error
  (deg, angle of the relative rotation);
- ``accel_mm``: mean acceleration error of the joint centres, ``|a_est - a_true|`` with
  ``a_f = p_{f+1} - 2 p_f + p_{f-1}`` in mm per frame^2 (jitter);
- ``occluded_deg``: mean absolute hinge error of a link's joint on the frames where that
  link is less than 30 % visible in the true render (``visibility`` of ``truth.npz``),
  over all such (link, frame) pairs; ``occluded_pairs`` counts them; per link in
  ``occluded_by_link``.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel.body import get_body
from bodymodel.errors import InputError
from bodymodel.fileio import load_npz
from bodymodel.formats.motion_files import load_motion_npz
from bodymodel.kinematics import joint_centres
from bodymodel.rotations import angle_difference
from bodymodel.skeleton import HINGES, JOINT_NAMES, LINK_NAMES, LINKS, ROOT_POS, ROOT_QUAT

OCCLUDED_BELOW = 0.3


def hinge_errors_deg(qpos: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """(..., 30) absolute hinge-angle errors (deg) of poses (..., 37) against the truth.

    The short way round (at most 180 degrees): a hinge a whole turn off the truth is
    right. Everything that scores hinge angles (``hitogata evaluate``, the self-check,
    the benchmarks) scores them with this.
    """
    q, t = np.asarray(qpos, dtype=np.float64), np.asarray(truth, dtype=np.float64)
    return np.degrees(angle_difference(q[..., HINGES], t[..., HINGES]))


def hinge_error_deg(qpos: np.ndarray, truth: np.ndarray) -> float:
    """The mean of :func:`hinge_errors_deg` over frames and hinges (deg)."""
    return float(hinge_errors_deg(qpos, truth).mean())


@dataclass(frozen=True)
class Metrics:
    """Errors of an estimate (see the module docstring for each)."""

    frames: int
    hinge_deg: float
    mpjpe_mm: float
    root_mm: float
    root_deg: float
    accel_mm: float
    occluded_deg: float
    occluded_pairs: int
    per_joint_deg: dict[str, float] = field(default_factory=dict)
    occluded_by_link: dict[str, float] = field(default_factory=dict)

    def to_json(self) -> dict:
        return asdict(self)

    def table(self) -> str:
        """A short human-readable summary."""
        occ = (
            f"{self.occluded_deg:.2f} deg over {self.occluded_pairs} link-frames"
            if self.occluded_pairs
            else "none"
        )
        lines = [
            f"frames evaluated      {self.frames} (keyframes excluded)",
            f"hinge angle error     {self.hinge_deg:.2f} deg",
            f"joint position error  {self.mpjpe_mm:.1f} mm",
            f"root position error   {self.root_mm:.1f} mm",
            f"root orientation      {self.root_deg:.2f} deg",
            f"acceleration error    {self.accel_mm:.2f} mm/frame^2",
            f"occluded links (<30%) {occ}",
        ]
        return "\n".join(lines)


def evaluate_qpos(
    est: np.ndarray,
    truth: np.ndarray,
    key_frames: np.ndarray | None = None,
    visibility: np.ndarray | None = None,
    body=None,
) -> Metrics:
    """Metrics of estimated poses (F, 37) against true poses (F, 37) of the same frames.

    Args:
        est: (F, 37) estimate.
        truth: (F, 37) truth, frame for frame.
        key_frames: frame numbers (0-based, of these F frames) to leave out.
        visibility: (F, 11) true visible fraction of each link.
        body: the body for joint positions (default body if None).
    """
    est, truth = np.asarray(est, float), np.asarray(truth, float)
    if est.shape != truth.shape:
        raise InputError(f"estimate has {est.shape[0]} frames but the truth {truth.shape[0]}")
    n = len(est)
    keep = np.ones(n, bool)
    if key_frames is not None:
        k = np.asarray(key_frames, dtype=np.int64)
        keep[k[(k >= 0) & (k < n)]] = False
    if not keep.any():
        raise InputError("every frame is a keyframe: nothing to evaluate")
    body = body or get_body()
    err = hinge_errors_deg(est, truth)
    hinge = err[keep]
    pe = joint_centres(body, est)
    pt = joint_centres(body, truth)
    mpjpe = 1000 * np.linalg.norm(pe - pt, axis=-1)[keep].mean()
    root = 1000 * np.linalg.norm(est[:, ROOT_POS] - truth[:, ROOT_POS], axis=1)[keep].mean()
    rel = Rotation.from_quat(est[:, ROOT_QUAT], scalar_first=True).inv() * Rotation.from_quat(
        truth[:, ROOT_QUAT], scalar_first=True
    )
    root_deg = float(np.degrees(rel.magnitude()[keep]).mean())
    accel = 0.0
    if n >= 3:
        ae = pe[2:] - 2 * pe[1:-1] + pe[:-2]
        at = pt[2:] - 2 * pt[1:-1] + pt[:-2]
        accel = (
            float(1000 * np.linalg.norm(ae - at, axis=-1)[keep[1:-1]].mean())
            if keep[1:-1].any()
            else 0.0
        )
    per_joint = {j: float(hinge[:, 3 * i : 3 * i + 3].mean()) for i, j in enumerate(JOINT_NAMES)}
    occ_sum, occ_n, by_link = 0.0, 0, {}
    if visibility is not None:
        vis = np.asarray(visibility, float)
        if vis.shape != (n, len(LINK_NAMES)):
            raise InputError(
                f"visibility must have shape ({n}, {len(LINK_NAMES)}), got {vis.shape}"
            )
        for li, lk in enumerate(LINKS[1:], start=1):
            j = JOINT_NAMES.index(lk.joint)
            frames = keep & (vis[:, li] < OCCLUDED_BELOW)
            if frames.any():
                e = err[frames, 3 * j : 3 * j + 3].mean(1)
                by_link[lk.name] = float(e.mean())
                occ_sum += float(e.sum())
                occ_n += int(frames.sum())
    return Metrics(int(keep.sum()), float(hinge.mean()), float(mpjpe), float(root), root_deg, accel,
                   occ_sum / occ_n if occ_n else float("nan"), occ_n, per_joint, by_link)  # fmt: skip


def evaluate_files(est_path: str | os.PathLike, truth_path: str | os.PathLike) -> Metrics:
    """Metrics of an estimate file against a truth file (``truth.npz`` of ``hitogata synth``).

    The estimate's ``start_frame`` (if any) aligns it with the truth; keyframes are
    the estimate's ``key_frames`` (video frame numbers), else the truth's.
    """
    est = load_motion_npz(est_path)
    truth = load_motion_npz(truth_path)
    est_extra = load_npz(est_path)
    truth_extra = load_npz(truth_path)
    start = int(est_extra.get("start_frame", 0))
    stop = start + est.n_frames
    if stop > truth.n_frames:
        raise InputError(
            f"{est_path} covers frames {start}..{stop - 1} but {truth_path} has {truth.n_frames}"
        )
    keys = est_extra.get("key_frames", truth_extra.get("key_frames"))
    keys = None if keys is None else np.asarray(keys, dtype=np.int64) - start
    vis = truth_extra.get("visibility")
    vis = None if vis is None else np.asarray(vis)[start:stop]
    return evaluate_qpos(est.qpos, truth.qpos[start:stop], keys, vis, get_body(truth.body))
