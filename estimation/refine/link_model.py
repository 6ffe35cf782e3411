"""One link's model in its solve: control values to channel values to poses to samples.

Every degree of freedom is a piecewise cubic Bezier curve over the frame number
(:mod:`estimation.refine.splines`). In the solve of one link (level by level,
:mod:`estimation.refine.optimizer`) the lower levels are fixed and the link's own curves
move:

- **control values** ``x``: (nr * nmv,) row-major: the nr control rows that move (every
  row but the keyframes' own values, which stay unless the keyframes are free) times the
  nmv moving channels. The link's nch channels are the root's 6 (position in m, and a
  rotation correction vector in rad relative to the spline's own orientation) or a
  joint's 3 hinge angles (rad); a hinge whose anatomical range is at most
  ``held_range_deg`` wide is held (:func:`held_dof`): it keeps its value and costs the
  solve nothing.
- **channel values**: (F, nch) per frame, ``base + bf @ x`` (``bf``: the moving rows'
  Bernstein weights per frame, at most four nonzero: the Bezier locality the Jacobian
  uses).
- **poses**: the link's world rotation and origin per frame (a hinge turns the link
  about its parent's frame; its origin does not move).
- **surface samples**: points and normals on the link's geoms (the root is fitted from
  the trunk: pelvis, torso and head, which move rigidly with it), held in the link's
  frame and placed in the world by the poses.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel.dynamics.inverse import LINK_DOFS
from bodymodel.kinematics import link_poses
from bodymodel.ranges import joint_range_deg
from bodymodel.rotations import continuous_quaternions, hinge_matrices
from bodymodel.skeleton import (
    DOF_NAMES,
    HINGE_DOF,
    HINGE_QPOS,
    LINK_NAMES,
    LINKS,
    ROOT_POS,
    ROOT_QUAT,
)
from estimation.refine.occlusion import visibility
from estimation.refine.settings import EstimateSettings
from estimation.refine.splines import MotionSpline
from estimation.refine.terms.term import LinkView
from estimation.refine.video_terms import VideoTerms

TRUNK: tuple[int, ...] = tuple(LINK_NAMES.index(n) for n in ("pelvis", "torso", "head"))
"""The links the root is fitted from (the limbs are still at the spline and would drag it)."""
_QPOS_OF_DOF = HINGE_QPOS - HINGE_DOF  # a hinge's qpos index is its dof index plus this


def held_dof(dof: int, held_range_deg: float) -> bool:
    """Whether a link's solve leaves DOF ``dof`` (0..35, ``DOF_NAMES``) at its current
    value: a hinge of at most ``held_range_deg`` of anatomical range (the root's six
    channels are never held)."""
    return dof >= HINGE_DOF and bool(np.ptp(joint_range_deg(DOF_NAMES[dof])) <= held_range_deg)


class LinkModel:
    """One link's control values, channel values, poses and surface samples.

    Args:
        terms: the shared video terms (the body, its surface samples).
        settings: the run's settings (``free_keys``, ``held_range_deg``, ``max_samples``,
            ``seed``).
        ms: the current motion spline.
        ms0: the spline through the keyframes (the initial estimate, same knots).
        link: index into ``LINK_NAMES``.
        key_weights: (K,) the trust in each keyframe (below 1: its value is free).

    Attributes:
        rows: (nr,) the control rows that move.
        ch: (nch,) the link's DOF indices (0..35).
        mv: (nmv,) the channels the solve moves (indices into ``ch``).
        x0: (nr * nmv,) the current control values; ``xs`` the spline's.
        bf: (F, nr) the moving rows' Bernstein weights per frame.
        base: (F, nch) the channel values from everything but the moving values.
        nz_rows, nz_w: (F, 4) each frame's control rows of nonzero weight and the weights.
        knot_w: (n_knots,) the trust in each knot's keyframe value (1 elsewhere).
        links: the links whose samples the solve sees (the link; the trunk for the root).
        owner: (N,) the link of each sample; ``local_pts``, ``local_nrm``: (F, N, 3) the
            samples in the link's frame, frame by frame.
    """

    def __init__(self, terms: VideoTerms, settings: EstimateSettings, ms: MotionSpline,
                 ms0: MotionSpline, link: int, key_weights: np.ndarray | None = None) -> None:  # fmt: skip
        self.ms, self.link, self.camera = ms, link, terms.camera
        spline = ms.spline
        self.n_frames = round(float(spline.knots[-1])) + 1
        self.frames = np.arange(self.n_frames)
        free = spline.free_rows.copy()
        # the trust in each knot's keyframe value: below 1 it is free (a fitted pose)
        # (the spline's key knots are the keyframes, in order)
        self.knot_w = np.ones(len(spline.knots))
        if key_weights is not None:
            self.knot_w[np.asarray(spline.key)] = key_weights
        if settings.free_keys:
            free[0::3] = True
        free[0::3] |= self.knot_w < 1.0
        self.rows = np.flatnonzero(free)
        self.ch = np.arange(LINK_DOFS[link].start, LINK_DOFS[link].stop)
        self.mv = np.flatnonzero([not held_dof(d, settings.held_range_deg) for d in self.ch])
        self.nmv = len(self.mv)
        nr = len(self.rows)
        basis = spline.basis(self.frames)
        self.bf = basis[:, self.rows]
        self.control = np.array(spline.control)
        x_all = self.control[np.ix_(self.rows, self.ch)]  # (nr, nch): every channel's free rows
        self.x_all = x_all.ravel()
        self.x0 = x_all[:, self.mv].ravel()
        moving = self.ch[self.mv]
        self.xs = np.asarray(ms0.spline.control)[np.ix_(self.rows, moving)].ravel()
        full = basis @ self.control[:, self.ch]
        self.base = full.copy()
        self.base[:, self.mv] -= self.bf @ x_all[:, self.mv]
        self.base_all = full - self.bf @ x_all  # every channel's, the held ones too
        self.nr = nr
        self.qpos = ms.qpos(self.frames)
        pos, rot = link_poses(terms.body, self.qpos)
        self.start_pos, self.start_rot = pos, rot
        self.base_rot = ms.base_rotation(self.frames)
        parent = LINKS[link].parent
        if parent is not None:
            self.r_par = rot[:, LINK_NAMES.index(parent)]
            self.p_link = pos[:, link]  # a hinge does not move the link's origin
        # each frame's nonzero Bernstein weights (at most 4): the locality of the controls
        order = np.argsort(self.bf == 0, axis=1, kind="stable")[:, :4]
        self.nz_rows = order
        self.nz_w = np.take_along_axis(self.bf, order, axis=1)
        self._samples(terms, settings, pos, rot)

    def _samples(self, terms: VideoTerms, settings: EstimateSettings, pos: np.ndarray,
                 rot: np.ndarray) -> None:  # fmt: skip
        """The surface samples the solve sees, in the link's frame, frame by frame."""
        link = self.link
        links = list(TRUNK) if link == 0 else [link]
        rng = np.random.default_rng(settings.seed + 7919 * link)
        per = max(settings.max_samples // len(links), 8)
        pts, nrm, owner = [], [], []
        r_a, p_a = rot[:, link], pos[:, link]
        for d in links:
            smp = terms.samples[d]
            idx = np.arange(len(smp))
            if len(idx) > per:
                idx = np.sort(rng.choice(idx, per, replace=False))
            r_rel = np.einsum("fji,fjk->fik", r_a, rot[:, d])
            p_rel = np.einsum("fji,fj->fi", r_a, pos[:, d] - p_a)
            pts.append(np.einsum("fij,nj->fni", r_rel, smp.points[idx]) + p_rel[:, None])
            nrm.append(np.einsum("fij,nj->fni", r_rel, smp.normals[idx]))
            owner.append(np.full(len(idx), d))
        self.links = links
        self.local_pts = np.concatenate(pts, axis=1)
        self.local_nrm = np.concatenate(nrm, axis=1)
        self.owner = np.concatenate(owner)

    def channel_values(self, x: np.ndarray) -> np.ndarray:
        """(F, nch) the link's channel values for (nr * nmv,) control values ``x``."""
        values = self.base.copy()
        values[:, self.mv] += self.bf @ x.reshape(self.nr, self.nmv)
        return values

    def all_channel_values(self, x_all: np.ndarray) -> np.ndarray:
        """(F, nch) the channel values for (nr * nch,) control values of every channel."""
        return self.base_all + self.bf @ x_all.reshape(self.nr, len(self.ch))

    def pose(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The link's (F, 3, 3) world rotation and (F, 3) origin at (F, nch) channel values."""
        if self.link == 0:
            rot = (self.base_rot * Rotation.from_rotvec(values[:, 3:6])).as_matrix()
            return rot, values[:, 0:3]
        return self.r_par @ hinge_matrices(values), self.p_link

    def view(self, values: np.ndarray, normals: bool) -> LinkView:
        """The link's samples in the world and the image at (F, nch) channel values, with
        their world normals when ``normals``."""
        rot, origin = self.pose(values)
        pts = np.einsum("fij,fnj->fni", rot, self.local_pts) + origin[:, None, :]
        nrm = np.einsum("fij,fnj->fni", rot, self.local_nrm) if normals else None
        uv, _ = self.camera.project(pts)
        return LinkView(values, rot, origin, pts, nrm, np.nan_to_num(uv, nan=-1e3))

    def qpos_of(self, values: np.ndarray) -> np.ndarray:
        """(F, 37) the motion's poses with the link at (F, nch) channel values."""
        q = self.qpos.copy()
        if self.link == 0:
            q[:, ROOT_POS] = values[:, 0:3]
            rot = self.base_rot * Rotation.from_rotvec(values[:, 3:6])
            q[:, ROOT_QUAT] = continuous_quaternions(rot.as_quat(scalar_first=True))
        else:
            q[:, self.ch + _QPOS_OF_DOF] = values
        return q

    def updated(self, x: np.ndarray) -> MotionSpline:
        """The motion spline with this link's control values set to ``x``."""
        c = self.control.copy()
        c[np.ix_(self.rows, self.ch[self.mv])] = x.reshape(self.nr, self.nmv)
        return self.ms.with_spline(self.ms.spline.with_control(c))


def start_visibility(model: LinkModel, terms: VideoTerms, min_cos: float
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Which of the link's samples the camera sees at the start of the solve.

    Returns:
        ``(visible, facing, weight)``: (F, N) bool, visible (facing the camera, inside the
        image, not behind another link in the depth cache, not at a grazing angle below
        ``min_cos``); (F, N) bool, facing the camera; (F, N) the visible fraction of each
        sample's link in each frame.
    """
    v0 = model.view(model.channel_values(model.x0), normals=True)
    wp, wn = v0.points, v0.normals
    assert wn is not None
    vis = np.zeros(wp.shape[:2], bool)
    facing = np.einsum("fni,fni->fn", wn, terms.camera.position - wp) > 0
    weight = np.zeros(wp.shape[:2])
    for d in model.links:
        cols = model.owner == d
        v = visibility(terms.camera, wp[:, cols], wn[:, cols], terms.cache.occluders(d),
                       min_cos=min_cos)  # fmt: skip
        seen = visibility(terms.camera, wp[:, cols], wn[:, cols], None)
        frac = v.sum(1) / np.maximum(seen.sum(1), 1)
        vis[:, cols] = v
        weight[:, cols] = frac[:, None]
    return vis, facing, weight
