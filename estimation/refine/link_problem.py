"""One link's least-squares problem: its terms added up, their Jacobian, the solve.

:class:`LinkProblem` puts together, for the link being fitted over frames 0 .. F-1,

- the model (:class:`~estimation.refine.link_model.LinkModel`): control values, channel
  values, poses, surface samples; the samples' visibility is fixed at the start;
- the terms (:mod:`estimation.refine.terms`), in the order of the residual vector: the
  image terms (luminance, silhouette, cover, landmarks, bone directions), the torques,
  the prior towards the spline and, for the root, the depth prior;
- :meth:`LinkProblem.jacobian`: sparse, by finite differences in the channel values: an
  image term's frame f depends on frame f's values only and each value is a fixed blend
  of at most four control values (Bezier locality), so one probe per channel, shifting
  that channel in all frames at once, gives every image column; the torques take three
  (:meth:`~estimation.refine.terms.torque.TorqueTerm.jacobian`);
- :meth:`LinkProblem.solve`: the coarse search (:mod:`estimation.refine.search`), then
  ``scipy`` (:func:`scipy.optimize.least_squares`, trust-region reflective with LSMR
  steps) or ``nlopt`` (BOBYQA, derivative-free, on the sum of squares); the result is
  kept only if its objective is not above the start's.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.optimize import least_squares

from estimation.refine.link_model import LinkModel, start_visibility
from estimation.refine.search import search as coarse_search
from estimation.refine.settings import EstimateSettings
from estimation.refine.splines import MotionSpline
from estimation.refine.terms.cover import cover_term
from estimation.refine.terms.landmark import landmark_terms
from estimation.refine.terms.luminance import LuminanceTerm
from estimation.refine.terms.prior import DepthPrior, PriorTerm, prior_weights
from estimation.refine.terms.silhouette import SIL_CAP_PX, SilhouetteTerm
from estimation.refine.terms.term import ImageTerm
from estimation.refine.terms.torque import TorqueTerm
from estimation.refine.video_terms import VideoTerms

_FD_STEP = 1e-4  # finite-difference step in the channel values (rad, m)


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
        key_weights: (K,) the trust in each keyframe (below 1: free, with a prior).
    """

    search_target: np.ndarray  # (F, nch) channel values of the last search's path

    def __init__(self, terms: VideoTerms, settings: EstimateSettings, ms: MotionSpline,
                 ms0: MotionSpline, link: int, key_frames: np.ndarray, fps: float,
                 key_weights: np.ndarray | None = None) -> None:  # fmt: skip
        self.t, self.s, self.link, self.fps = terms, settings, link, fps
        m = self.model = LinkModel(terms, settings, ms, ms0, link, key_weights)
        # what the search reads (estimation.refine.search.SearchProblem)
        self.ch, self.mv, self.nmv, self.rows = m.ch, m.mv, m.nmv, m.rows
        self.bf, self.base, self.n_frames, self.x0 = m.bf, m.base, m.n_frames, m.x0
        self.vis, self.facing, self.vis_weight = start_visibility(m, terms, settings.min_cos)
        lum = LuminanceTerm(terms.images, settings.luminance, settings.reference, key_frames,
                            self.vis, self.vis_weight, m.owner, m.links, terms.shading)  # fmt: skip
        self.ref_a, self.ref_b = lum.ref_a, lum.ref_b
        image: list[ImageTerm] = [lum, SilhouetteTerm(terms.silhouette_distance, self.facing,
                                                      m.owner, settings.silhouette)]  # fmt: skip
        if settings.cover > 0 and terms.cache.mask is not None:
            start = m.view(m.channel_values(m.x0), normals=False).points
            rng = np.random.default_rng(settings.seed + 104729 * link)
            cover = cover_term(terms.fg, terms.cache.mask, m.links, terms.camera, start,
                               settings.cover, settings.cover_pixels, rng, SIL_CAP_PX)  # fmt: skip
            if cover is not None:
                image.append(cover)
        image += landmark_terms(terms.body, terms.camera, terms.landmarks, m.start_pos,
                                m.start_rot, link, settings.landmark_weight,
                                settings.landmark_direction_weight,
                                settings.landmark_direction_sigma, settings.landmark_cap)  # fmt: skip
        self.image_terms = image
        self._normals = any(t.needs_normals for t in image)
        v0 = self.channel_values(self.x0)
        lum.calibrate(self._measure(v0), settings.luminance_robust, settings.beta)
        self.torque: TorqueTerm | None = None
        if settings.method == "patent" and settings.alpha > 0 and not (settings.fixed_base
                                                                        and link == 0):  # fmt: skip
            self.torque = TorqueTerm(terms.body, fps, settings.fixed_base, link, m.qpos_of, v0,
                                     settings.alpha)  # fmt: skip

        # the prior probes every channel, the held ones too (the best-seen of them sets
        # the gates): at control values of all nch channels
        def luminance(x_all: np.ndarray) -> np.ndarray:
            return lum.residuals(lum.measure(m.view(m.all_channel_values(x_all), self._normals)))

        pw = prior_weights(settings, link, m.ch, m.rows, ms.spline.key, m.x_all, luminance,
                           m.knot_w, m.mv)  # fmt: skip
        self.stiffness, self.narrow = pw.stiffness, pw.narrow
        self.prior = PriorTerm(pw.weights, m.xs)
        self.depth = (DepthPrior(settings.depth_prior, terms.camera.rotation[:, 2], m.xs, m.nmv)
                      if link == 0 else None)  # fmt: skip

    # --- the model --------------------------------------------------------------------

    def channel_values(self, x: np.ndarray) -> np.ndarray:
        """(F, nch) this link's channel values for (nr * nmv,) control values ``x``."""
        return self.model.channel_values(x)

    def updated(self, x: np.ndarray) -> MotionSpline:
        """The motion spline with this link's control values set to ``x``."""
        return self.model.updated(x)

    def _measure(self, values: np.ndarray) -> dict[str, np.ndarray]:
        """Every image term's per-frame quantities at (F, nch) channel values."""
        view = self.model.view(values, self._normals)
        q: dict[str, np.ndarray] = {}
        for term in self.image_terms:
            q.update(term.measure(view))
        return q

    # --- the objective ----------------------------------------------------------------

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """The residual vector of this link's objective at control values ``x``."""
        values = self.channel_values(x)
        q = self._measure(values)
        parts = [t.residuals(q) for t in self.image_terms]
        if self.torque is not None:
            parts.append(self.torque.residuals(values))
        parts.append(self.prior.residuals(x))
        if self.depth is not None:
            parts.append(self.depth.residuals(x))
        return np.concatenate(parts)

    def cost(self, x: np.ndarray) -> float:
        """The link's objective (sum of squared residuals) at ``x``."""
        r = self.residuals(x)
        return float(r @ r)

    def jacobian(self, x: np.ndarray) -> sp.csr_matrix:
        """Sparse Jacobian of :meth:`residuals` (see the module docstring)."""
        nch = self.nmv  # parameters per control row; k-th moves channel mv[k]
        values = self.channel_values(x)
        q0 = self._measure(values)
        h = _FD_STEP
        dq = []
        for c in self.mv:
            vp = values.copy()
            vp[:, c] += h
            qp = self._measure(vp)
            dq.append({k: (qp[k] - q0[k]) / h for k in q0})
        nz_w, nz_rows = self.model.nz_w, self.model.nz_rows
        rows, cols, vals = [], [], []
        offset = 0
        for term in self.image_terms:
            for block in term.blocks:
                coef = block.coef
                slope = term.block_slope(block, q0)
                if slope is not None:
                    coef = coef * slope
                r_idx = np.arange(len(coef))
                for sign, fr, col in block.parts:
                    w = nz_w[fr]
                    ctrl = nz_rows[fr]
                    for c in range(nch):
                        d = (term.scale * sign) * coef * dq[c][block.quantity][fr, col]
                        e = d[:, None] * w
                        keep = e != 0
                        rows.append(offset + np.broadcast_to(r_idx[:, None], e.shape)[keep])
                        cols.append((ctrl * nch + c)[keep])
                        vals.append(e[keep])
                offset += len(coef)
        if self.torque is not None:
            t_rows, t_cols, t_vals, n_t = self.torque.jacobian(values, self.mv, nz_rows, nz_w, h)
            rows += [offset + r for r in t_rows]
            cols += t_cols
            vals += t_vals
            offset += n_t
        for term in (self.prior, self.depth):
            if term is not None:
                r, c, v, n_rows = term.jacobian()
                rows.append(offset + r)
                cols.append(c)
                vals.append(v)
                offset += n_rows
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(offset, len(x)))  # fmt: skip

    def terms(self, x: np.ndarray) -> dict[str, float]:
        """Each term's share of the objective at ``x``."""
        out = self.data_terms(self.channel_values(x))
        out["prior"] = self.prior.value(x)
        return out

    def data_terms(self, values: np.ndarray, torque_values: np.ndarray | None = None
                   ) -> dict[str, float]:  # fmt: skip
        """The data terms (image terms and torque) at (F, nch) channel values.

        Unlike :meth:`terms` this takes values per frame, so any motion can be scored,
        the truth included (the priors need control values and are left out).
        ``torque_values`` (default ``values``) are the values the torques are taken of.
        """
        q = self._measure(values)
        out = {t.name: t.value(q) for t in self.image_terms}
        if self.torque is not None:
            out["torque"] = self.torque.value(values if torque_values is None else torque_values)
        return out

    def frame_costs_from_values(self, values: np.ndarray, torque: bool = True,
                                owner: int | None = None) -> np.ndarray:  # fmt: skip
        """(F,) image terms (and torque) of the objective per frame, at channel values.

        With ``owner`` only the rows that measure that link's own surface count (and the
        rows of terms that measure no single link's).
        """
        q = self._measure(values)
        out = np.zeros(self.n_frames)
        for term in self.image_terms:
            for block in term.blocks:
                r = term.scale * term.block_residuals(block, q)
                links = term.row_links(block) if owner is not None else None
                if links is not None:
                    r = r * (links == owner)
                out += np.bincount(block.frames, weights=r * r, minlength=self.n_frames)
        if torque and self.torque is not None:
            out[1:-1] += self.torque.frame_costs(values)
        return out

    # --- solving ----------------------------------------------------------------------

    def search(self, x: np.ndarray) -> np.ndarray:
        """The coarse search from control values ``x`` (:func:`estimation.refine.search.search`)."""
        return coarse_search(self, x)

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
