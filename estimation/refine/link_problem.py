"""One link's least-squares problem: the model, its residuals, their Jacobian, the solve.

:class:`LinkProblem` holds, for the link being fitted and the frames 0 .. F-1,

- the model: the link's (nr * nmv,) control values ``x`` (nr control rows that move,
  nmv of its nch channels: 6 for the root, position in m and a rotation correction
  vector in rad relative to the spline's own orientation; 3 hinge angles in rad for any
  other link, less the held ones, whose anatomical range is at most ``held_range_deg``:
  they keep their values and cost the solve nothing) give (F, nch) channel values, the
  link's world rotation and origin per frame, and the world positions of its surface
  samples (held in the link's frame);
- the residuals (see :mod:`estimation.refine.terms.costs`): luminance (``beta``), silhouette
  (samples that fall off the person's silhouette or out of the image pay their
  distance, capped at 5 pixels), torque (``alpha``, N m), the prior towards the spline
  (:mod:`estimation.refine.terms.prior`) and, for the root, its motion along the optical axis tied to
  the spline's; the visibility of the samples is fixed at the start of the solve;
- :meth:`LinkProblem.jacobian`: a sparse Jacobian by finite differences in the channel
  values (the Bezier locality makes one probe per channel enough for the image terms
  and three for the torques);
- :meth:`LinkProblem.solve`: the coarse search (:mod:`estimation.refine.search`), then
  ``scipy`` (:func:`scipy.optimize.least_squares`, trust-region reflective with LSMR
  steps) or ``nlopt`` (BOBYQA, derivative-free, on the sum of squares); the result is
  kept only if its objective is not above the start's.

A hand-written Levenberg-Marquardt on the normal equations was tried and dropped: on the
walk benchmark (keyframes every 15, noise 3 deg) it gave 4.47 deg at 0.31 s per frame
against scipy's 4.43 deg at 0.38 s.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

import estimation.refine.terms.costs as costs
from bodymodel.dynamics.inverse import LINK_DOFS
from bodymodel.kinematics import link_poses
from bodymodel.ranges import joint_range_deg
from bodymodel.rotations import continuous_quaternions, hinge_matrices
from bodymodel.skeleton import DOF_NAMES, LINK_NAMES, LINKS
from estimation.refine.occlusion import SurfaceSamples, descendants, sample_pixels, visibility
from estimation.refine.search import search as coarse_search
from estimation.refine.settings import EstimateSettings
from estimation.refine.splines import MotionSpline
from estimation.refine.terms.costs import robust_residuals, robust_slope
from estimation.refine.terms.cover import (
    CoverTargets,
    cover_residuals,
    cover_targets,
    sample_gap_px,
)
from estimation.refine.terms.landmark import (
    direction_errors,
    link_bones,
    link_point_indices,
    points_in_link_frame,
    saturated_errors,
)
from estimation.refine.terms.prior import prior_weights
from estimation.refine.video_terms import VideoTerms

_SIL_CAP_PX = 5.0
_LUMINANCE_BLOCKS = ("vals", "region")
_PER_SAMPLE_BLOCKS = (*_LUMINANCE_BLOCKS, "sil")  # filtered by owner in frame_costs_from_values
_COVER_SAMPLES = 160  # surface samples the cover term measures against
_TRUNK = [LINK_NAMES.index(n) for n in ("pelvis", "torso", "head")]


def held_dof(dof: int, held_range_deg: float) -> bool:
    """Whether a link's solve leaves DOF ``dof`` (0..35, ``DOF_NAMES``) at its current
    value: a hinge of at most ``held_range_deg`` of anatomical range (the root's six
    channels are never held)."""
    return dof >= 6 and bool(np.ptp(joint_range_deg(DOF_NAMES[dof])) <= held_range_deg)


class LinkProblem:
    """One link's least-squares problem over its control values.

    Args:
        terms: the shared video terms.
        settings: estimation settings, as the run uses them (``EstimateSettings.for_input``:
            with landmarks, their variants already in place).
        ms: the current motion spline.
        ms0: the initial (spline) estimate with the same knots, for the prior.
        link: index into ``LINK_NAMES``.
        key_frames: (K,) keyframe numbers (local).
        fps: frame rate.
        coarse: the coarse solve: the ``coarse_blur_px`` images and a silhouette term
            that reaches three times further.
    """

    search_target: np.ndarray  # (F, nch) channel values of the last search's path

    def __init__(self, terms: VideoTerms, settings: EstimateSettings, ms: MotionSpline,
                 ms0: MotionSpline, link: int, key_frames: np.ndarray, fps: float,
                 coarse: bool = False, key_weights: np.ndarray | None = None) -> None:  # fmt: skip
        self.t, self.s, self.ms, self.link, self.fps = terms, settings, ms, link, fps
        self.images = terms.images[settings.coarse_blur_px if coarse else settings.blur_px]
        self.sil_cap = _SIL_CAP_PX * (3.0 if coarse else 1.0)
        body = terms.body
        spline = ms.spline
        n_frames = round(float(spline.knots[-1])) + 1
        self.frames = np.arange(n_frames)
        free = spline.free_rows.copy()
        # the trust in each knot's keyframe value: below 1 it is free (a fitted pose)
        # (the spline's key knots are the keyframes, in order)
        knot_w = np.ones(len(spline.knots))
        if key_weights is not None:
            knot_w[np.asarray(spline.key)] = key_weights
        if settings.free_keys:
            free[0::3] = True
        free[0::3] |= knot_w < 1.0
        self.rows = np.flatnonzero(free)
        # the links whose joints move in this solve: the link and, with joint_children,
        # the links hanging from it (their estimate is only a start for their own level)
        self.free_links = [link]
        if settings.joint_children and link != 0:
            self.free_links += [i for i, lk in enumerate(LINKS) if lk.parent == LINK_NAMES[link]]
        self.ch = np.concatenate(
            [np.arange(LINK_DOFS[j].start, LINK_DOFS[j].stop) for j in self.free_links]
        )
        # the channels the solve moves (indices into ch): all but the held hinges, those
        # of at most held_range_deg of anatomical range, which keep their values
        self.mv = np.flatnonzero([not held_dof(d, settings.held_range_deg) for d in self.ch])
        self.nmv = len(self.mv)
        self.ch_of = {}
        col = 0
        for j in self.free_links:
            n_j = LINK_DOFS[j].stop - LINK_DOFS[j].start
            self.ch_of[j] = slice(col, col + n_j)
            col += n_j
        nr = len(self.rows)
        basis = spline.basis(self.frames)
        self.bf = basis[:, self.rows]
        control = np.array(spline.control)
        self.control = control
        moving = self.ch[self.mv]
        x_all = control[np.ix_(self.rows, self.ch)]  # (nr, nch): every channel's free rows
        self.x0 = x_all[:, self.mv].ravel()
        self.xs = np.asarray(ms0.spline.control)[np.ix_(self.rows, moving)].ravel()
        full = basis @ control[:, self.ch]
        self.base = full.copy()
        self.base[:, self.mv] -= self.bf @ x_all[:, self.mv]
        self.qpos = ms.qpos(self.frames)
        pos, rot = link_poses(body, self.qpos)
        self.base_rot = ms.base_rotation(self.frames)
        lk = LINKS[link]
        if lk.parent is not None:
            par = LINK_NAMES.index(lk.parent)
            self.r_par = rot[:, par]
            self.p_link = pos[:, link]  # a hinge does not move the link's origin
        self.offsets = {
            j: np.array(body.model.body_pos[body.link_ids[LINK_NAMES[j]]]) for j in self.free_links
        }
        # the subtree's samples in this link's frame, frame by frame
        # the root is fitted from the trunk: the limbs are still at the spline and would
        # drag it (the trunk's own joints are the least wrong there)
        sub = _TRUNK if link == 0 else (descendants(link) if settings.subtree else [link])
        rng = np.random.default_rng(settings.seed + 7919 * link)
        per = max(settings.max_samples // len(sub), 8)
        pts, nrm, owner, anchor_of = [], [], [], []
        for d in sub:
            smp: SurfaceSamples = terms.samples[d]
            idx = np.arange(len(smp))
            if len(idx) > per:
                idx = np.sort(rng.choice(idx, per, replace=False))
            anchor = d
            while anchor not in self.free_links:
                anchor = LINK_NAMES.index(LINKS[anchor].parent)
            r_a, p_a = rot[:, anchor], pos[:, anchor]
            r_rel = np.einsum("fji,fjk->fik", r_a, rot[:, d])
            p_rel = np.einsum("fji,fj->fi", r_a, pos[:, d] - p_a)
            pts.append(np.einsum("fij,nj->fni", r_rel, smp.points[idx]) + p_rel[:, None])
            nrm.append(np.einsum("fij,nj->fni", r_rel, smp.normals[idx]))
            owner.append(np.full(len(idx), d))
            anchor_of.append(np.full(len(idx), anchor))
        self.local_pts = np.concatenate(pts, axis=1)
        self.local_nrm = np.concatenate(nrm, axis=1)
        self.owner = np.concatenate(owner)
        anchors = np.concatenate(anchor_of)
        self.anchor_cols = {
            j: np.flatnonzero(anchors == j) for j in self.free_links if (anchors == j).any()
        }
        self.sub = sub
        self._landmarks_setup(terms, settings, pos, rot, link)
        # visibility at the start, fixed during the solve
        wp, wn = self._world(self.channel_values(self.x0))
        vis = np.zeros(wp.shape[:2], bool)
        facing = np.einsum("fni,fni->fn", wn, terms.camera.position - wp) > 0
        weight = np.zeros(wp.shape[:2])
        for d in sub:
            cols = self.owner == d
            v = visibility(
                terms.camera,
                wp[:, cols],
                wn[:, cols],
                terms.cache.occluders(d),
                min_cos=settings.min_cos,
            )
            seen = visibility(terms.camera, wp[:, cols], wn[:, cols], None)
            frac = v.sum(1) / np.maximum(seen.sum(1), 1)
            vis[:, cols] = v
            weight[:, cols] = frac[:, None]
        self.vis, self.facing, self.vis_weight = vis, facing, weight
        self._cover_setup(terms, settings, wp, link)
        a, b, wb = costs.reference_frames(n_frames, key_frames)
        self.ref_a, self.ref_b, self.w_b = a, b, wb
        self.torque_on = (
            settings.method == "patent"
            and settings.alpha > 0
            and not (settings.fixed_base and link == 0)
        )
        self.n_frames = n_frames
        # each frame's nonzero Bernstein weights (at most 4): the locality of the controls
        order = np.argsort(self.bf == 0, axis=1, kind="stable")[:, :4]
        self.nz_rows = order
        self.nz_w = np.take_along_axis(self.bf, order, axis=1)
        self._build_blocks(key_frames)
        self.lum_scale = 1.0
        self.tau_scale = 1.0
        v0 = self.channel_values(self.x0)
        q0 = self._quantities(v0)
        self.lum_c = 0.0
        if settings.luminance_robust > 0:  # the loss' scale: the start's spread
            raw = np.concatenate([self._raw_residuals(b, q0) for b in self.lum_blocks])
            raw = np.abs(raw[raw != 0])
            if len(raw):
                self.lum_c = float(settings.luminance_robust * 1.4826 * np.median(raw))
        lum0 = self._lum_residuals(q0)
        self.lum_scale = float(np.sqrt(settings.beta / max(float(lum0 @ lum0), 1e-12)))
        if self.torque_on:
            tau0 = self._torque_values(v0).ravel()
            self.tau_scale = float(np.sqrt(settings.alpha / max(float(tau0 @ tau0), 1e-12)))
        self.sil_w = float(np.sqrt(settings.silhouette / max(int(self.facing.sum()), 1)))

        # the prior probes every channel, the held ones too (the best-seen of them sets
        # the gates): at control values of all nch channels
        base_all = full - self.bf @ x_all

        def luminance(x: np.ndarray) -> np.ndarray:
            values = base_all + self.bf @ x.reshape(nr, len(self.ch))
            return self._lum_residuals(self._quantities(values))

        pw = prior_weights(settings, link, self.ch, self.rows, ms.spline.key, x_all.ravel(),
                           luminance, knot_w, self.mv)  # fmt: skip
        self.prior_w, self.stiffness, self.narrow = pw.weights, pw.stiffness, pw.narrow
        self.depth_w = float(np.sqrt(settings.depth_prior / nr) / 0.02) if link == 0 else 0.0

    def _cover_setup(self, terms: VideoTerms, settings: EstimateSettings, wp: np.ndarray,
                     link: int) -> None:  # fmt: skip
        """The cover block (:mod:`estimation.refine.terms.cover`), or None when it is off."""
        self.cover: CoverTargets | None = None
        self.cover_block = None
        if settings.cover <= 0 or terms.cache.mask is None:
            return
        rng = np.random.default_rng(settings.seed + 104729 * link)
        self.cover = cover_targets(terms.fg, terms.cache.mask, self.sub, 3 * self.sil_cap,
                                   settings.cover_pixels, rng, self.sil_cap)  # fmt: skip
        if self.cover.total <= 0:
            self.cover = None
            return
        # a subset of the samples is dense enough to say where the link's image is
        n_s = wp.shape[1]
        self.cover_cols = (np.sort(rng.choice(n_s, _COVER_SAMPLES, replace=False))
                           if n_s > _COVER_SAMPLES else np.arange(n_s))  # fmt: skip
        uv, _ = terms.camera.project(wp[:, self.cover_cols])
        self.cover_gap = sample_gap_px(np.nan_to_num(uv, nan=-1e3), self.cover)
        n_f, n_m = self.cover.weight.shape
        coef = np.sqrt(settings.cover * self.cover.weight / self.cover.total).ravel()
        self.cover_block = ("cover", coef, [(1.0, np.repeat(np.arange(n_f), n_m),
                                             np.tile(np.arange(n_m), n_f))])  # fmt: skip

    def _landmarks_setup(self, terms: VideoTerms, settings: EstimateSettings, pos: np.ndarray,
                         rot: np.ndarray, link: int) -> None:  # fmt: skip
        """The landmark block (:mod:`estimation.refine.terms.landmark`), or None without landmarks."""
        lt = terms.landmarks
        self.lmk_block = self.dir_block = None
        if lt is None or settings.landmark_weight <= 0:
            return
        self.lmk_points = link_point_indices(link)
        self.lmk_local = points_in_link_frame(terms.body, pos, rot, link)
        w = lt.weight[: len(pos), self.lmk_points]
        coef = np.sqrt(settings.landmark_weight / max(int((w > 0).sum()), 1)) * np.repeat(w, 2, 1)
        n_f, n_c = coef.shape
        self.lmk_block = ("lmk", coef.ravel(), [(1.0, np.repeat(np.arange(n_f), n_c),
                                                 np.tile(np.arange(n_c), n_f))])  # fmt: skip
        bones, points, self.dir_ends = link_bones(link)
        if lt.directions is None or settings.landmark_direction_weight <= 0 or not len(bones):
            return
        self.dir_bones = bones
        self.dir_local = points_in_link_frame(terms.body, pos, rot, link, points)
        w = lt.direction_weight[: len(pos), bones]
        coef = np.sqrt(settings.landmark_direction_weight / max(int((w > 0).sum()), 1))
        coef = coef * np.repeat(w, 3, 1)
        n_f, n_c = coef.shape
        self.dir_block = ("dir", coef.ravel(), [(1.0, np.repeat(np.arange(n_f), n_c),
                                                 np.tile(np.arange(n_c), n_f))])  # fmt: skip

    def _blocks(self) -> list[tuple[tuple, float]]:
        """The image blocks with their scales, in the order of the residuals."""
        out = [(b, self.lum_scale) for b in self.lum_blocks] + [(self.sil_block, self.sil_w)]
        if self.cover_block is not None:
            out.append((self.cover_block, 1.0))
        if self.lmk_block is not None:
            out.append((self.lmk_block, 1.0))
        if self.dir_block is not None:
            out.append((self.dir_block, 1.0))
        return out

    # --- the model --------------------------------------------------------------------

    def channel_values(self, x: np.ndarray) -> np.ndarray:
        """(F, nch) this link's channel values for (nr * nmv,) control values ``x``."""
        values = self.base.copy()
        values[:, self.mv] += self.bf @ x.reshape(len(self.rows), self.nmv)
        return values

    def _poses(self, values: np.ndarray) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """World (F, 3, 3) rotation and (F, 3) origin of each free link."""
        k = self.link
        if k == 0:
            rot = (self.base_rot * Rotation.from_rotvec(values[:, 3:6])).as_matrix()
            return {0: (rot, values[:, 0:3])}
        r_k = self.r_par @ hinge_matrices(values[:, self.ch_of[k]])
        out = {k: (r_k, self.p_link)}
        for j in self.free_links[1:]:
            # children hang at a fixed offset in the link's frame (link frames carry no
            # rotation at rest), turned by their own three hinges
            out[j] = (
                r_k @ hinge_matrices(values[:, self.ch_of[j]]),
                self.p_link + r_k @ self.offsets[j],
            )
        return out

    def _world(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pts, nrm = self._world_at(self._poses(values), normals=True)
        assert nrm is not None
        return pts, nrm

    def _world_at(self, poses: dict[int, tuple[np.ndarray, np.ndarray]], normals: bool
                  ) -> tuple[np.ndarray, np.ndarray | None]:  # fmt: skip
        """(F, N, 3) world points of the samples at ``poses`` (:meth:`_poses`) and, with
        ``normals``, their (F, N, 3) world normals (else None)."""
        pts = np.empty_like(self.local_pts)
        nrm = np.empty_like(self.local_nrm) if normals else None
        for j, cols in self.anchor_cols.items():
            rot, pos = poses[j]
            pts[:, cols] = np.einsum("fij,fnj->fni", rot, self.local_pts[:, cols]) + pos[:, None, :]
            if nrm is not None:
                nrm[:, cols] = np.einsum("fij,fnj->fni", rot, self.local_nrm[:, cols])
        return pts, nrm

    def _quantities(self, values: np.ndarray) -> dict[str, np.ndarray]:
        """Per-frame image measurements; frame f's depend on frame f's values only."""
        poses = self._poses(values)
        shading = self.t.shading
        pts, nrm = self._world_at(poses, normals=shading is not None)
        uv, _ = self.t.camera.project(pts)
        uv = np.nan_to_num(uv, nan=-1e3)
        vals = sample_pixels(self.images, uv)
        if shading is not None and nrm is not None:  # the albedo: brightness over shading
            vals = shading.albedo(vals, nrm)
        out = {"vals": vals,
               "sil": np.minimum(self.t.silhouette_distance(uv) / self.sil_cap, 1.0)}  # fmt: skip
        if self.cover_block is not None:
            out["cover"] = cover_residuals(uv[:, self.cover_cols], self.cover, self.cover_gap,
                                           self.sil_cap)  # fmt: skip
        if self.lmk_block is not None:
            rot_k, pos_k = poses[self.link]
            world = np.einsum("fij,fnj->fni", rot_k, self.lmk_local) + pos_k[:, None, :]
            out["lmk"] = saturated_errors(self.t.camera, world, self.t.landmarks, self.lmk_points,
                                          self.s.landmark_cap)  # fmt: skip
            if self.dir_block is not None:
                ends = np.einsum("fij,fnj->fni", rot_k, self.dir_local) + pos_k[:, None, :]
                out["dir"] = direction_errors(self.t.camera.rotation, ends, self.t.landmarks,
                                              self.dir_bones, self.dir_ends,
                                              self.s.landmark_direction_sigma,
                                              self.s.landmark_cap)  # fmt: skip
        if self.s.luminance == "region":
            out["region"] = np.stack(
                [costs.region_means(out["vals"][:, self.owner == d], self.vis[:, self.owner == d])
                 for d in self.sub], axis=1)  # fmt: skip
        return out

    def _build_blocks(self, key_frames: np.ndarray) -> None:
        """Residual rows as ``coef * sum(sign * Q[frame, column])`` over a few terms."""
        n_f, n_s = self.vis.shape
        f_all = np.repeat(np.arange(n_f), n_s)
        n_all = np.tile(np.arange(n_s), n_f)
        vis, w = self.vis, self.vis_weight
        blocks: list[tuple[str, np.ndarray, list[tuple[float, np.ndarray, np.ndarray]]]] = []
        if self.s.luminance == "region":
            frac = np.stack([w[:, self.owner == d][:, 0] for d in self.sub], axis=1)
            fr = np.repeat(np.arange(1, n_f), len(self.sub))
            col = np.tile(np.arange(len(self.sub)), n_f - 1)
            blocks.append(("region", frac[fr, col], [(1.0, fr, col), (-1.0, fr - 1, col)]))
        else:
            if self.s.reference in ("keyframe", "both"):
                for ref, wr in ((self.ref_a, 1.0 - self.w_b), (self.ref_b, self.w_b)):
                    coef = (np.sqrt(wr)[:, None] * w * (vis & vis[ref])).ravel()
                    blocks.append(("vals", coef, [(1.0, f_all, n_all), (-1.0, ref[f_all], n_all)]))
            if self.s.reference in ("previous", "both"):
                keep = f_all >= 1
                coef = (w * (vis & np.roll(vis, 1, axis=0))).ravel()[keep]
                blocks.append(("vals", coef, [(1.0, f_all[keep], n_all[keep]),
                                              (-1.0, f_all[keep] - 1, n_all[keep])]))  # fmt: skip
        self.lum_blocks = blocks
        self.sil_block = ("sil", self.facing.ravel().astype(float), [(1.0, f_all, n_all)])

    @staticmethod
    def _raw_residuals(block: tuple, q: dict[str, np.ndarray]) -> np.ndarray:
        name, coef, terms = block
        acc = np.zeros(len(coef))
        for sign, fr, col in terms:
            acc += sign * q[name][fr, col]
        return coef * acc

    def _block_residuals(self, block: tuple, q: dict[str, np.ndarray]) -> np.ndarray:
        """A block's residuals; the luminance ones through the robust loss when it is on."""
        r = self._raw_residuals(block, q)
        if self.lum_c > 0 and block[0] in _LUMINANCE_BLOCKS:
            return robust_residuals(r, self.lum_c)
        return r

    def _lum_residuals(self, q: dict[str, np.ndarray]) -> np.ndarray:
        return self.lum_scale * np.concatenate(
            [self._block_residuals(b, q) for b in self.lum_blocks]
        )

    def _qpos_with(self, values: np.ndarray) -> np.ndarray:
        q = self.qpos.copy()
        if self.link == 0:
            q[:, 0:3] = values[:, 0:3]
            rot = self.base_rot * Rotation.from_rotvec(values[:, 3:6])
            q[:, 3:7] = continuous_quaternions(rot.as_quat(scalar_first=True))
        else:
            q[:, self.ch + 1] = values  # qpos index = dof index + 1 past the root
        return q

    def _torque_values(self, values: np.ndarray) -> np.ndarray:
        """(F-2, nch) the joint's torques (N m; N for the root force)."""
        tau = costs.joint_torques(self.t.body, self._qpos_with(values), self.fps, self.s.fixed_base)
        return np.hstack([costs.link_torque(tau, j) for j in self.free_links])

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """The residual vector of this link's objective at control values ``x``."""
        values = self.channel_values(x)
        q = self._quantities(values)
        # the image blocks in the Jacobian's order
        parts = [scale * self._block_residuals(b, q) for b, scale in self._blocks()]
        if self.torque_on:
            parts.append(self.tau_scale * self._torque_values(values).ravel())
        parts.append(self.prior_w * (x - self.xs))
        if self.link == 0:
            axis = self.t.camera.rotation[:, 2]
            dx = (x - self.xs).reshape(len(self.rows), self.nmv)[:, 0:3]
            parts.append(self.depth_w * (dx @ axis))
        return np.concatenate(parts)

    def jacobian(self, x: np.ndarray) -> sp.csr_matrix:
        """Sparse Jacobian of :meth:`residuals` (finite differences in the channel values).

        Frame f's image measurements depend on frame f's values only and each value is
        a fixed combination of at most four control values (Bezier locality), so one
        probe per channel, shifting that channel in all frames at once, gives every
        image column; the torque of frame f depends on frames f-1..f+1, so three probes
        per channel (frames in three classes mod 3) give the torque columns.
        """
        nch = self.nmv  # parameters per control row; k-th moves channel mv[k]
        values = self.channel_values(x)
        q0 = self._quantities(values)
        h = 1e-4
        dq = []
        for c in self.mv:
            vp = values.copy()
            vp[:, c] += h
            qp = self._quantities(vp)
            dq.append({k: (qp[k] - q0[k]) / h for k in q0})
        rows, cols, vals = [], [], []
        offset = 0

        def add_block(block: tuple, scale: float) -> int:
            name, coef, terms = block
            r_idx = np.arange(len(coef))
            if self.lum_c > 0 and name in _LUMINANCE_BLOCKS:  # the robust loss' slope
                coef = coef * robust_slope(self._raw_residuals(block, q0), self.lum_c)
            for sign, fr, col in terms:
                w = self.nz_w[fr]
                ctrl = self.nz_rows[fr]
                for c in range(nch):
                    d = (scale * sign) * coef * dq[c][name][fr, col]
                    e = d[:, None] * w
                    keep = e != 0
                    rows.append(offset + np.broadcast_to(r_idx[:, None], e.shape)[keep])
                    cols.append((ctrl * nch + c)[keep])
                    vals.append(e[keep])
            return len(coef)

        for b, scale in self._blocks():
            offset += add_block(b, scale)
        if self.torque_on:
            tau0 = self._torque_values(values)
            g = np.arange(self.n_frames - 2)
            nj = tau0.shape[1]
            for c, ch in enumerate(self.mv):
                for k in range(3):
                    vp = values.copy()
                    vp[np.arange(self.n_frames) % 3 == k, ch] += h
                    dtau = self.tau_scale * (self._torque_values(vp) - tau0) / h
                    fk = g + ((k - g) % 3)  # the frame of class k among g, g+1, g+2
                    w, ctrl = self.nz_w[fk], self.nz_rows[fk]
                    for j in range(nj):
                        e = dtau[:, j][:, None] * w
                        keep = e != 0
                        rows.append(offset + np.broadcast_to((g * nj + j)[:, None], e.shape)[keep])
                        cols.append((ctrl * nch + c)[keep])
                        vals.append(e[keep])
            offset += len(g) * nj
        n = len(x)
        rows.append(offset + np.arange(n))
        cols.append(np.arange(n))
        vals.append(self.prior_w)
        offset += n
        if self.link == 0:
            axis = self.t.camera.rotation[:, 2]
            nr = len(self.rows)
            rows.append(offset + np.repeat(np.arange(nr), 3))
            cols.append((np.arange(nr)[:, None] * nch + np.arange(3)).ravel())
            vals.append(np.tile(self.depth_w * axis, nr))
            offset += nr
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(offset, n))  # fmt: skip

    def terms(self, x: np.ndarray) -> dict[str, float]:
        """Each term's share of the objective at ``x``."""
        out = self.data_terms(self.channel_values(x))
        pr = self.prior_w * (x - self.xs)
        out["prior"] = float(pr @ pr)
        return out

    def data_terms(self, values: np.ndarray, torque_values: np.ndarray | None = None
                   ) -> dict[str, float]:  # fmt: skip
        """The data terms (luminance, silhouette, torque) at (F, nch) channel values.

        Unlike :meth:`terms` this takes values per frame, so any motion can be scored,
        the truth included (the priors need control values and are left out).
        ``torque_values`` (default ``values``) are the values the torques are taken of.
        """
        q = self._quantities(values)
        lum = self._lum_residuals(q)
        sil = self.sil_w * self._block_residuals(self.sil_block, q)
        out = {"luminance": float(lum @ lum), "silhouette": float(sil @ sil)}
        if self.cover_block is not None:
            c = self._block_residuals(self.cover_block, q)
            out["cover"] = float(c @ c)
        if self.lmk_block is not None:
            lmk = self._block_residuals(self.lmk_block, q)
            out["landmarks"] = float(lmk @ lmk)
        if self.dir_block is not None:
            d = self._block_residuals(self.dir_block, q)
            out["directions"] = float(d @ d)
        if self.torque_on:
            tv = values if torque_values is None else torque_values
            tau = self.tau_scale * self._torque_values(tv).ravel()
            out["torque"] = float(tau @ tau)
        return out

    def search(self, x: np.ndarray) -> np.ndarray:
        """The coarse search from control values ``x`` (see :func:`estimation.refine.search.search`)."""
        return coarse_search(self, x)

    def frame_costs_from_values(self, values: np.ndarray, torque: bool = True,
                                owner: int | None = None) -> np.ndarray:  # fmt: skip
        """(F,) image terms (and torque) of the objective per frame, at channel values.

        With ``owner`` only the samples on that link's own surface count.
        """
        q = self._quantities(values)
        out = np.zeros(self.n_frames)
        for block, scale in self._blocks():
            r = scale * self._block_residuals(block, q)
            frames, cols = block[2][0][1], block[2][0][2]
            if owner is not None and block[0] in _PER_SAMPLE_BLOCKS:
                r = r * (self.owner[cols] == owner)
            out += np.bincount(frames, weights=r * r, minlength=self.n_frames)
        if torque and self.torque_on:
            tau = self.tau_scale * self._torque_values(values)
            out[1:-1] += (tau * tau).sum(1)
        return out

    def cost(self, x: np.ndarray) -> float:
        """The link's objective (sum of squared residuals) at ``x``."""
        r = self.residuals(x)
        return float(r @ r)

    # --- solving ----------------------------------------------------------------------

    def solve(self, start: np.ndarray | None = None) -> tuple[np.ndarray, float, float, int]:
        """Minimise from ``start`` (default the current values).

        Returns:
            ``(x, cost_before, cost_after, evaluations)``; the cost before is that of the
            current values ``x0``, and ``x`` is ``x0`` unless it is not worse.
        """
        x0 = self.x0
        c0 = self.cost(x0)
        xs = x0 if start is None else np.asarray(start, dtype=np.float64)
        if self.s.search:
            xs = self.search(xs)
        if self.s.optimizer == "nlopt":
            x, nfev = self._solve_nlopt(xs)
        else:
            res = least_squares(self.residuals, xs, jac=self.jacobian, method="trf",
                                tr_solver="lsmr", x_scale="jac", max_nfev=self.s.max_iter,
                                ftol=1e-4, xtol=1e-6)  # fmt: skip
            x, nfev = res.x, int(res.nfev + (res.njev or 0) * (self.nmv + 1))
        c1 = self.cost(x)
        if not c1 <= c0:  # never worse than the start (also catches NaN)
            x, c1 = x0, c0
        return x, c0, c1, nfev

    def _solve_nlopt(self, x0: np.ndarray) -> tuple[np.ndarray, int]:
        import nlopt

        nlopt.srand(self.s.seed)
        n = len(x0)
        opt = nlopt.opt(nlopt.LN_BOBYQA, n)
        count = [0]

        def f(x: np.ndarray, grad: np.ndarray) -> float:
            count[0] += 1
            return self.cost(x)

        opt.set_min_objective(f)
        step = np.full(n, 0.01)
        if self.link == 0:
            step = np.where(np.arange(n) % self.nmv < 3, 0.005, 0.01)
        opt.set_initial_step(step)
        opt.set_maxeval(2 * n + 1 + self.s.max_iter * n)
        opt.set_ftol_rel(1e-4)
        try:
            x = opt.optimize(x0.copy())
        except (nlopt.RoundoffLimited, RuntimeError, ValueError):
            x = x0
        return np.asarray(x), count[0]

    def updated(self, x: np.ndarray) -> MotionSpline:
        """The motion spline with this link's control values set to ``x``."""
        c = self.control.copy()
        c[np.ix_(self.rows, self.ch[self.mv])] = x.reshape(len(self.rows), self.nmv)
        return self.ms.with_spline(self.ms.spline.with_control(c))
