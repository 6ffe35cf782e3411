"""The hierarchical optimiser (【0014】, eq. 15): level by level, link by link.

Starting from the Hermite spline through the keyframes (subdivided by de Casteljau so
that knots lie at most ``knot_step`` frames apart), each link's control values are
moved to minimise its objective while the lower levels stay fixed: level 0 (pelvis,
the six root channels), level 1 (torso, thighs), level 2 (head, upper arms, shanks),
level 3 (forearms).

- The pelvis is fitted from the trunk's surface (pelvis, torso, head): the limbs are
  still at the spline then and would drag it.
- Any other link is fitted from its own surface. Its children are still at the spline
  when it is solved (a shank can be 60 degrees off there), so their surfaces would drag
  it: on the walk benchmark (keyframes every 15, 3 deg noise) fitting from the subtree
  gave 3.83 deg against 3.43 from the link's own surface (``subtree`` and
  ``joint_children`` bring the older behaviour back).

Per link the objective is a sum of squared residuals (see :mod:`estimation.costs`):

- luminance (``beta``): per-sample intensity differences (``pixel``, against the
  bracketing keyframes by default) or differences of region means (``region``),
  weighted by each link's visible fraction, normalised by their value at the start;
- torque (``alpha``): the joint torques per frame (eq. 13), normalised likewise; zero
  in the ``luminance`` method, absent for the pelvis with ``fixed_base``;
- silhouette: samples that fall off the person's silhouette (the video minus its median
  frame) or out of the image pay their distance to it (capped at 5 pixels);
- prior towards the spline, per degree of freedom, weighted by how little the image
  constrains it (METHOD.md, "What a quick trial showed"): a probe measures the
  luminance term's stiffness ``H_d`` for a uniform shift of each channel; a DOF below
  5 % of the link's best-seen one is held with ``prior * H_max``, one above 25 % is free
  (a small floor keeps the problem well posed);
- root depth: the pelvis' motion along the optical axis (which one camera hardly sees)
  is tied to the spline's.

Each solve starts with a coarse search (``search``): the luminance basin is about
+-10 degrees wide and a knee can be 60 degrees off the spline between keyframes (100 on
the run), so shifts of the flexion channel across the hinge's anatomical range (of the
root's position and rotation, +-15 cm and +-24.5 deg) are scored frame by frame (one
evaluation scores a shift for all frames, as frame f's image terms depend on frame f's
pose only), a smooth path through the scores is found by dynamic programming
(:func:`smooth_path`, Viterbi), and the spline is fitted to it.

Backends: ``scipy`` (default): :func:`scipy.optimize.least_squares`, trust-region
reflective (``trf``) with LSMR steps and a sparse Jacobian built by finite differences in
the channel values (:meth:`LinkProblem.jacobian`: the Bezier locality makes one probe
per channel enough for the image terms and three for the torques). A hand-written
Levenberg-Marquardt on the normal equations was tried and dropped: on the walk benchmark
(keyframes every 15, noise 3 deg) it gave 4.47 deg at 0.31 s per frame against scipy's
4.43 deg at 0.38 s. ``nlopt``: BOBYQA (derivative-free) on the sum of squares. Either
way a link's result is kept only if its objective is not above its start, so the
optimiser never makes it worse.

Depth and masks are rendered once per level (:class:`~estimation.occlusion.DepthCache`
re-renders only frames whose pose moved by more than ``move_px`` pixels); visibility is
fixed during one link's solve.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import asdict, dataclass, field

import cv2
import numpy as np
import scipy.sparse as sp
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from bodymodel.body import Body
from bodymodel.camera import Camera
from bodymodel.dynamics import LINK_DOFS
from bodymodel.errors import InputError
from bodymodel.kinematics import link_poses
from bodymodel.ranges import joint_range_deg
from bodymodel.render import BodyRenderer
from bodymodel.skeleton import DOF_NAMES, LINK_NAMES, LINKS, links_at_level
from estimation import costs
from estimation.occlusion import (
    DepthCache,
    SurfaceSamples,
    descendants,
    sample_pixels,
    surface_samples,
    visibility,
)
from estimation.splines import MotionSpline

os.environ.setdefault("MUJOCO_GL", "egl")

METHODS = ("spline", "luminance", "patent")
OPTIMIZERS = ("scipy", "nlopt")
_SIL_CAP_PX = 5.0
_RANGE_MARGIN = np.deg2rad(5.0)  # the search may go this far past a hinge's range
_TRUNK = [LINK_NAMES.index(n) for n in ("pelvis", "torso", "head")]
_PROBE = {"angle": np.deg2rad(1.0), "position": 0.01}


@dataclass(frozen=True)
class EstimateSettings:
    """How to estimate (defaults chosen on the benchmark, see README).

    Attributes:
        method: ``spline`` (the initial estimate alone), ``luminance`` (alpha = 0) or
            ``patent`` (torque plus luminance).
        luminance: ``pixel`` or ``region`` (eq. 14's two forms).
        reference: for ``pixel``: ``keyframe`` (template at the bracketing keyframes),
            ``previous`` (frame f-1) or ``both``.
        optimizer: ``scipy`` (least_squares, trf) or ``nlopt`` (BOBYQA).
        fixed_base: the patent's fixed base for the torques.
        alpha: weight of the torque term (its share at the start of a solve).
        beta: weight of the luminance term (its share at the start).
        silhouette: weight of the silhouette term (cost of a subtree entirely off the
            silhouette, in the units where the luminance term starts at ``beta``).
        prior: strength of the sensitivity-weighted prior towards the spline.
        depth_prior: weight of the root depth prior (cost of a 2 cm mean depth drift).
        narrow_range_deg: hinges whose anatomical range is at most this wide (knee and
            elbow sideways tilt) get the full prior whatever the image says.
        knot_step: largest knot spacing after subdivision (frames).
        max_iter: iterations (function evaluations) per link solve.
        passes: sweeps over all levels.
        max_samples: surface samples per subtree in one link's solve.
        blur_px: Gaussian blur of the frames (pixels, sigma) for smoother costs.
        coarse_blur_px: blur of a first, coarse solve of each link (0: none), whose
            silhouette term also reaches three times further.
        min_cos: drop samples seen at a grazing angle (normal to camera cosine below
            this): their pixels mix the link with what lies behind it.
        move_px: re-render a frame when its pose moved this far on the image (pixels).
        search: before the local solve, search shifts of the flexion (the root's
            rotation) frame by frame and fit the spline to a smooth path through the
            best (see :meth:`LinkProblem.search`).
        search_deg: the largest shift searched (deg), within the hinge's anatomical
            range.
        search_root_deg: the largest shift of the root's rotation searched (deg).
        search_root_m: the largest shift of the root's position searched (m), across
            the optical axis.
        search_step_deg: the grid step of the search (deg; 0.35 times for the root).
        search_smooth: weight of the path's smoothness in the search (per 10 deg).
        subtree: fit a link from its whole subtree's surface (the links it carries, at
            their current relative pose) instead of its own (the root: from the trunk
            either way).
        joint_children: move the joints of the links hanging from a link in its solve
            too (their result is only the start of their own level's solve), so that a
            child that is still at the spline does not drag its parent.
        free_keys: let keyframe values move (with a prior of ``key_sigma_deg``) when the
            keyframes are not trusted; by default they stay exactly as given.
        key_sigma_deg: standard deviation of that prior (deg; cm for root positions).
        seed: seed of the sample subsets (and nlopt), so that runs repeat exactly.
    """

    method: str = "patent"
    luminance: str = "pixel"
    reference: str = "keyframe"
    optimizer: str = "scipy"
    fixed_base: bool = False
    alpha: float = 0.2
    beta: float = 1.0
    silhouette: float = 0.5
    prior: float = 0.5
    depth_prior: float = 1.0
    narrow_range_deg: float = 40.0
    knot_step: int = 5
    max_iter: int = 10
    passes: int = 1
    max_samples: int = 500
    blur_px: float = 1.0
    coarse_blur_px: float = 0.0
    min_cos: float = 0.35
    move_px: float = 1.0
    search: bool = True
    search_deg: float = 150.0
    search_root_deg: float = 24.5
    search_root_m: float = 0.15
    search_step_deg: float = 5.0
    search_smooth: float = 0.1
    subtree: bool = False
    joint_children: bool = False
    free_keys: bool = False
    key_sigma_deg: float = 3.0
    seed: int = 0

    def __post_init__(self) -> None:
        checks = (("method", METHODS), ("luminance", costs.LUMINANCE_FORMS),
                  ("reference", costs.REFERENCES), ("optimizer", OPTIMIZERS))  # fmt: skip
        for name, allowed in checks:
            if getattr(self, name) not in allowed:
                raise InputError(
                    f"{name} must be one of {', '.join(allowed)}, got {getattr(self, name)!r}"
                )
        for name in ("alpha", "beta", "silhouette", "prior", "depth_prior", "blur_px",
                     "coarse_blur_px", "move_px", "search_deg", "search_root_deg",
                     "search_root_m", "search_smooth"):  # fmt: skip
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise InputError(f"{name} must be a number >= 0, got {v}")
        if not (np.isfinite(self.search_step_deg) and self.search_step_deg > 0):
            raise InputError(f"search_step_deg must be > 0, got {self.search_step_deg}")
        if self.knot_step < 1 or self.max_iter < 1 or self.passes < 1 or self.max_samples < 10:
            raise InputError("knot_step, max_iter, passes must be >= 1 and max_samples >= 10")


@dataclass
class LinkReport:
    """One link's solve: objective before and after, evaluations, seconds."""

    level: int
    link: str
    cost_before: float
    cost_after: float
    evaluations: int
    seconds: float
    params: int
    terms_before: dict[str, float] = field(default_factory=dict)
    terms_after: dict[str, float] = field(default_factory=dict)


@dataclass
class EstimateResult:
    """The estimate and how it was reached.

    Attributes:
        qpos: (F, 37) poses of the estimated frames.
        spline_qpos: (F, 37) the initial spline estimate.
        links: per-link reports in solve order.
        seconds: wall time of the whole estimate (s).
        renders: depth/mask renders made.
    """

    qpos: np.ndarray
    spline_qpos: np.ndarray
    links: list[LinkReport]
    seconds: float
    renders: int
    settings: EstimateSettings

    def report(self) -> dict:
        """JSON-ready report: per level and link, cost before and after, evaluations, seconds."""
        levels: dict[str, list] = {}
        for r in self.links:
            levels.setdefault(str(r.level), []).append(asdict(r))
        n = len(self.qpos)
        return {
            "settings": asdict(self.settings),
            "frames": n,
            "seconds": self.seconds,
            "seconds_per_frame": self.seconds / max(n, 1),
            "renders": self.renders,
            "levels": levels,
        }


def _axis_rotations(angles: np.ndarray) -> np.ndarray:
    """(F, 3, 3) ``Rx(a) Ry(b) Rz(c)`` for (F, 3) hinge angles (MuJoCo's joint order)."""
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


def smooth_path(
    costs: np.ndarray, states: np.ndarray, fixed: np.ndarray, smooth: float
) -> np.ndarray:
    """The sequence of states minimising per-frame costs plus a smoothness penalty (Viterbi).

    Args:
        costs: (S, F) cost of state s in frame f (inf: not allowed).
        states: (S,) the state values (in the units the penalty is per).
        fixed: (F,) bool, frames held at the state nearest 0.
        smooth: weight of ``(states[j] - states[i]) ** 2`` between consecutive frames,
            with the costs in units of their mean over the frames that are not fixed.

    Returns:
        (F,) int, the state index of each frame.
    """
    n_s, n_f = costs.shape
    free = ~np.asarray(fixed)
    seen = costs[:, free][np.isfinite(costs[:, free])]
    u = costs / max(float(seen.mean()) if seen.size else 1.0, 1e-30)
    zero = int(np.argmin(np.abs(states)))
    u[:, ~free] = np.where(np.arange(n_s)[:, None] == zero, 0.0, np.inf)
    pair = smooth * (states[:, None] - states[None, :]) ** 2
    acc = u[:, 0].copy()
    back = np.zeros((n_f, n_s), np.int64)
    for f in range(1, n_f):
        tot = acc[:, None] + pair  # from state i (rows) to state j (columns)
        back[f] = np.argmin(tot, axis=0)
        acc = tot[back[f], np.arange(n_s)] + u[:, f]
    path = np.zeros(n_f, np.int64)
    path[-1] = int(np.argmin(acc))
    for f in range(n_f - 1, 0, -1):
        path[f - 1] = back[f, path[f]]
    return path


class VideoTerms:
    """What every link solve shares: frames, silhouette distances, samples, the cache."""

    def __init__(self, body: Body, camera: Camera, frames: np.ndarray, settings: EstimateSettings,
                 renderer: BodyRenderer) -> None:  # fmt: skip
        self.body = body
        self.camera = camera
        f, h, w = frames.shape
        if (w, h) != camera.size:
            raise InputError(
                f"the camera is {camera.width}x{camera.height} but the video is {w}x{h}"
            )
        raw = np.asarray(frames, dtype=np.float32)
        # blurred copies by sigma (pixels): coarse to fine, as on an image pyramid
        self.images: dict[float, np.ndarray] = {}
        for sigma in {settings.blur_px, settings.coarse_blur_px} - {0.0}:
            self.images[sigma] = np.stack([cv2.GaussianBlur(im, (0, 0), sigma) for im in raw])
        self.images[0.0] = raw
        # the person's silhouette: what differs from the median frame (a fixed camera)
        step = max(1, f // 60)
        background = np.median(raw[::step], axis=0)
        diff = np.abs(
            cv2.GaussianBlur(raw.reshape(f * h, w), (0, 0), 1.0).reshape(f, h, w) - background
        )
        self.dist = np.empty((f, h, w), np.float32)
        kernel = np.ones((3, 3), np.uint8)
        for i in range(f):
            fg = cv2.morphologyEx((diff[i] > 0.04).astype(np.uint8), cv2.MORPH_OPEN, kernel)
            if fg.any():
                self.dist[i] = cv2.distanceTransform(1 - fg, cv2.DIST_L2, 3)
            else:
                self.dist[i] = 0.0  # no silhouette found: the term says nothing
        self.samples = surface_samples(body)
        self.cache = DepthCache(renderer, body, settings.move_px)
        self.rng_seed = settings.seed

    def silhouette_distance(self, uv: np.ndarray) -> np.ndarray:
        """(F, N) distance (pixels) of projections to the silhouette, outside the image too."""
        h, w = self.camera.height, self.camera.width
        u = np.nan_to_num(uv[..., 0], nan=-1e3)
        v = np.nan_to_num(uv[..., 1], nan=-1e3)
        outside = np.hypot(np.maximum(0, -u) + np.maximum(0, u - (w - 1)),
                           np.maximum(0, -v) + np.maximum(0, v - (h - 1)))  # fmt: skip
        inside = sample_pixels(self.dist, np.stack([u, v], -1))
        return inside + outside


class LinkProblem:
    """One link's least-squares problem over its control values.

    Args:
        terms: the shared video terms.
        settings: estimation settings.
        ms: the current motion spline.
        ms0: the initial (spline) estimate with the same knots, for the prior.
        link: index into ``LINK_NAMES``.
        key_frames: (K,) keyframe numbers (local).
        fps: frame rate.
    """

    def __init__(self, terms: VideoTerms, settings: EstimateSettings, ms: MotionSpline,
                 ms0: MotionSpline, link: int, key_frames: np.ndarray, fps: float,
                 coarse: bool = False) -> None:  # fmt: skip
        self.t, self.s, self.ms, self.link, self.fps = terms, settings, ms, link, fps
        self.images = terms.images[settings.coarse_blur_px if coarse else settings.blur_px]
        self.sil_cap = _SIL_CAP_PX * (3.0 if coarse else 1.0)
        body = terms.body
        spline = ms.spline
        n_frames = round(float(spline.knots[-1])) + 1
        self.frames = np.arange(n_frames)
        free = spline.free_rows.copy()
        if settings.free_keys:
            free[0::3] = True
        self.rows = np.flatnonzero(free)
        # the links whose joints move in this solve: the link and, with joint_children,
        # the links hanging from it (their estimate is only a start for their own level)
        self.free_links = [link]
        if settings.joint_children and link != 0:
            self.free_links += [i for i, lk in enumerate(LINKS) if lk.parent == LINK_NAMES[link]]
        self.ch = np.concatenate(
            [np.arange(LINK_DOFS[j].start, LINK_DOFS[j].stop) for j in self.free_links]
        )
        self.ch_of = {}
        col = 0
        for j in self.free_links:
            n_j = LINK_DOFS[j].stop - LINK_DOFS[j].start
            self.ch_of[j] = slice(col, col + n_j)
            col += n_j
        nr, nch = len(self.rows), len(self.ch)
        basis = spline.basis(self.frames)
        self.bf = basis[:, self.rows]
        control = np.array(spline.control)
        self.control = control
        self.x0 = control[np.ix_(self.rows, self.ch)].ravel()
        self.xs = np.asarray(ms0.spline.control)[np.ix_(self.rows, self.ch)].ravel()
        self.base = basis @ control[:, self.ch] - self.bf @ control[np.ix_(self.rows, self.ch)]
        self.qpos = ms.qpos(self.frames)
        pos, rot = link_poses(body, self.qpos)
        self.chart = Rotation.from_quat(ms.chart, scalar_first=True)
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
        # visibility at the start, fixed during the solve
        wp, wn = self._world(self._values(self.x0))
        vis = np.zeros(wp.shape[:2], bool)
        facing = np.einsum("fni,fni->fn", wn, terms.camera.position - wp) > 0
        weight = np.zeros(wp.shape[:2])
        for d in sub:
            cols = self.owner == d
            v = visibility(
                terms.camera,
                wp[:, cols],
                wn[:, cols],
                terms.cache.other_depth(d),
                min_cos=settings.min_cos,
            )
            seen = visibility(
                terms.camera,
                wp[:, cols],
                wn[:, cols],
                np.full(terms.cache.depth.shape, np.inf, np.float32),
            )
            frac = v.sum(1) / np.maximum(seen.sum(1), 1)
            vis[:, cols] = v
            weight[:, cols] = frac[:, None]
        self.vis, self.facing, self.vis_weight = vis, facing, weight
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
        v0 = self._values(self.x0)
        lum0 = self._lum_residuals(self._quantities(v0))
        self.lum_scale = float(np.sqrt(settings.beta / max(float(lum0 @ lum0), 1e-12)))
        if self.torque_on:
            tau0 = self._torque_values(v0).ravel()
            self.tau_scale = float(np.sqrt(settings.alpha / max(float(tau0 @ tau0), 1e-12)))
        self.sil_w = float(np.sqrt(settings.silhouette / max(int(self.facing.sum()), 1)))
        self.prior_w = self._prior_weights(nr, nch)
        self.depth_w = float(np.sqrt(settings.depth_prior / nr) / 0.02) if link == 0 else 0.0

    # --- the model --------------------------------------------------------------------

    def _values(self, x: np.ndarray) -> np.ndarray:
        """(F, nch) this link's channel values for control values ``x``."""
        return self.base + self.bf @ x.reshape(len(self.rows), len(self.ch))

    def _poses(self, values: np.ndarray) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """World (F, 3, 3) rotation and (F, 3) origin of each free link."""
        k = self.link
        if k == 0:
            rot = (self.chart * Rotation.from_rotvec(values[:, 3:6])).as_matrix()
            return {0: (rot, values[:, 0:3])}
        r_k = self.r_par @ _axis_rotations(values[:, self.ch_of[k]])
        out = {k: (r_k, self.p_link)}
        for j in self.free_links[1:]:
            # children hang at a fixed offset in the link's frame (link frames carry no
            # rotation at rest), turned by their own three hinges
            out[j] = (
                r_k @ _axis_rotations(values[:, self.ch_of[j]]),
                self.p_link + r_k @ self.offsets[j],
            )
        return out

    def _world(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        poses = self._poses(values)
        pts = np.empty_like(self.local_pts)
        nrm = np.empty_like(self.local_nrm)
        for j, cols in self.anchor_cols.items():
            rot, pos = poses[j]
            pts[:, cols] = np.einsum("fij,fnj->fni", rot, self.local_pts[:, cols]) + pos[:, None, :]
            nrm[:, cols] = np.einsum("fij,fnj->fni", rot, self.local_nrm[:, cols])
        return pts, nrm

    def _quantities(self, values: np.ndarray) -> dict[str, np.ndarray]:
        """Per-frame image measurements; frame f's depend on frame f's values only."""
        poses = self._poses(values)
        pts = np.empty_like(self.local_pts)
        for j, cols in self.anchor_cols.items():
            rot, pos = poses[j]
            pts[:, cols] = np.einsum("fij,fnj->fni", rot, self.local_pts[:, cols]) + pos[:, None, :]
        uv, _ = self.t.camera.project(pts)
        uv = np.nan_to_num(uv, nan=-1e3)
        out = {"vals": sample_pixels(self.images, uv),
               "sil": np.minimum(self.t.silhouette_distance(uv) / self.sil_cap, 1.0)}  # fmt: skip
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
    def _block_residuals(block: tuple, q: dict[str, np.ndarray]) -> np.ndarray:
        name, coef, terms = block
        acc = np.zeros(len(coef))
        for sign, fr, col in terms:
            acc += sign * q[name][fr, col]
        return coef * acc

    def _lum_residuals(self, q: dict[str, np.ndarray]) -> np.ndarray:
        return self.lum_scale * np.concatenate(
            [self._block_residuals(b, q) for b in self.lum_blocks]
        )

    def _qpos_with(self, values: np.ndarray) -> np.ndarray:
        q = self.qpos.copy()
        if self.link == 0:
            q[:, 0:3] = values[:, 0:3]
            quat = (self.chart * Rotation.from_rotvec(values[:, 3:6])).as_quat(scalar_first=True)
            q[:, 3:7] = quat * np.where(quat[:, :1] < 0, -1.0, 1.0)
        else:
            q[:, self.ch + 1] = values  # qpos index = dof index + 1 past the root
        return q

    def _torque_values(self, values: np.ndarray) -> np.ndarray:
        """(F-2, nch) the joint's torques (N m; N for the root force)."""
        tau = costs.joint_torques(self.t.body, self._qpos_with(values), self.fps, self.s.fixed_base)
        return np.hstack([costs.link_torque(tau, j) for j in self.free_links])

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """The residual vector of this link's objective at control values ``x``."""
        values = self._values(x)
        q = self._quantities(values)
        parts = [self._lum_residuals(q), self.sil_w * self._block_residuals(self.sil_block, q)]
        if self.torque_on:
            parts.append(self.tau_scale * self._torque_values(values).ravel())
        parts.append(self.prior_w * (x - self.xs))
        if self.link == 0:
            axis = self.t.camera.rotation[:, 2]
            dx = (x - self.xs).reshape(len(self.rows), len(self.ch))[:, 0:3]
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
        nch = len(self.ch)
        values = self._values(x)
        q0 = self._quantities(values)
        h = 1e-4
        dq = []
        for c in range(nch):
            vp = values.copy()
            vp[:, c] += h
            qp = self._quantities(vp)
            dq.append({k: (qp[k] - q0[k]) / h for k in q0})
        rows, cols, vals = [], [], []
        offset = 0

        def add_block(block: tuple, scale: float) -> int:
            name, coef, terms = block
            r_idx = np.arange(len(coef))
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

        for b in self.lum_blocks:
            offset += add_block(b, self.lum_scale)
        offset += add_block(self.sil_block, self.sil_w)
        if self.torque_on:
            tau0 = self._torque_values(values)
            g = np.arange(self.n_frames - 2)
            nj = tau0.shape[1]
            for c in range(nch):
                for k in range(3):
                    vp = values.copy()
                    vp[np.arange(self.n_frames) % 3 == k, c] += h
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
        values = self._values(x)
        q = self._quantities(values)
        lum = self._lum_residuals(q)
        sil = self.sil_w * self._block_residuals(self.sil_block, q)
        out = {"luminance": float(lum @ lum), "silhouette": float(sil @ sil)}
        if self.torque_on:
            tau = self.tau_scale * self._torque_values(values).ravel()
            out["torque"] = float(tau @ tau)
        pr = self.prior_w * (x - self.xs)
        out["prior"] = float(pr @ pr)
        return out

    def search(self, x: np.ndarray) -> np.ndarray:
        """A coarse search frame by frame, a smooth path through it, a spline fit to that.

        A local method only finds what lies within a few degrees (the luminance basin is
        about +-10 degrees wide); between keyframes 15 frames apart a knee can be 60
        degrees off. With the keyframe template, the image terms of frame f depend on
        frame f's pose only, so one evaluation per trial shift scores that shift for
        every frame at once. Shifts of the link's flexion channel across its anatomical
        range (the root: its position across the optical axis, then each rotation
        channel, twice round; see :meth:`_search_shifts`) are scored on the link's own
        surface (its children are still at the spline and would pull it their way; the
        root: on the trunk's); the path of shifts that minimises the
        per-frame costs plus ``search_smooth`` times the squared change of shift from
        frame to frame (per 10 degrees, costs in units of their mean), with no shift at
        the keyframes, is found by dynamic programming (Viterbi). The control values
        are then fitted to the shifted curve by least squares (the keyframe values
        stay); the local solve starts from there, and :meth:`solve` still keeps the
        start if it is better.
        """
        if self.s.luminance != "pixel" or self.s.reference == "previous":
            return x
        nr, nch = len(self.rows), len(self.ch)
        fixed = np.zeros(self.n_frames, bool)
        fixed[np.asarray(self.ref_a)] = True
        fixed[np.asarray(self.ref_b)] = True
        values = self._values(x)
        target = values.copy()
        sl = self.ch_of[self.link]
        only = None if self.link == 0 else self.link  # the root: the whole trunk
        # each move: (the change of the channel values per unit of shift, its channel)
        moves: list[tuple[np.ndarray, int | None]] = []
        if self.link == 0:
            # the root: its position across the optical axis (a run bounces by 10 cm),
            # then each rotation channel, twice round; the depth prior holds the rest
            for axis in (self.t.camera.rotation[:, 1], self.t.camera.rotation[:, 0]):
                moves.append((np.concatenate([axis, np.zeros(nch - 3)]), None))
            moves += [(np.eye(nch)[c], c) for c in range(3, 6)]
            moves = moves * 2
        else:
            # flexion (y) only: in a walk or a run it is what the spline misses most;
            # shifts of the sideways and twist hinges found this way mostly mimic it
            moves = [(np.eye(nch)[sl.start + 1], sl.start + 1)]
        for direction, c in moves:
            shifts, allowed, unit = self._search_shifts(target, c)
            table = np.full((len(shifts), self.n_frames), np.inf)
            for i, d in enumerate(shifts):
                vt = target.copy()
                vt[~fixed] += d * direction
                fc = self.frame_costs_from_values(vt, torque=False, owner=only)
                table[i] = np.where(allowed[i] | fixed, fc, np.inf)
            path = smooth_path(table, shifts / unit, fixed, self.s.search_smooth)
            target[~fixed] += shifts[path][~fixed, None] * direction
        self.search_target = target
        # least squares fit of the control values to the found curve (own channels only)
        cols = np.arange(self.ch_of[self.link].start, self.ch_of[self.link].stop)
        xm = x.reshape(nr, nch).copy()
        lam = 1e-3 * float(np.trace(self.bf.T @ self.bf)) / nr
        a = self.bf.T @ self.bf + lam * np.eye(nr)
        rhs = self.bf.T @ (target[:, cols] - self.base[:, cols]) + lam * xm[:, cols]
        xm[:, cols] = np.linalg.solve(a, rhs)
        return xm.ravel()

    def _search_shifts(
        self, values: np.ndarray, c: int | None
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """The shifts the search tries along one move, where each is allowed, its unit.

        - A hinge (channel ``c`` of a link): every shift (rad) that takes some frame
          anywhere in the anatomical range (plus 5 degrees), up to ``search_deg`` (a
          run's knee can be 100 degrees off the spline); a shift is allowed in a frame
          where it lands in the range; the smoothness penalty is per 10 degrees.
        - The root's rotation (``c`` in 3..5): up to ``search_root_deg`` either way,
          everywhere, per 3.5 degrees.
        - The root's position (``c`` None): up to ``search_root_m`` (m), per 3.5 cm.

        Args:
            values: (F, nch) current channel values.

        Returns:
            ``(shifts, allowed, unit)``: (S,), (S, F) bool and the penalty's unit.
        """
        n_f = len(values)
        if c is None or (c < 6 and self.link == 0):
            if c is None:
                limit, step, unit = self.s.search_root_m, 0.01, 0.035
            else:
                limit = np.deg2rad(self.s.search_root_deg)
                step, unit = np.deg2rad(0.35 * self.s.search_step_deg), np.deg2rad(3.5)
            shifts = np.arange(-limit, limit + 1e-9, step)
            shifts -= shifts[np.argmin(np.abs(shifts))]  # zero is on the grid
            return shifts, np.ones((len(shifts), n_f), bool), unit
        current = values[:, c]
        step = np.deg2rad(self.s.search_step_deg)
        limit = np.deg2rad(self.s.search_deg)
        lo, hi = np.deg2rad(joint_range_deg(DOF_NAMES[self.ch[c]]))
        lo, hi = lo - _RANGE_MARGIN, hi + _RANGE_MARGIN
        down = min(limit, max(0.0, float(current.max()) - lo))
        up = min(limit, max(0.0, hi - float(current.min())))
        shifts = np.concatenate([-np.arange(step, down + 1e-9, step)[::-1], [0.0],
                                 np.arange(step, up + 1e-9, step)])  # fmt: skip
        landed = current[None, :] + shifts[:, None]
        allowed = (landed >= lo) & (landed <= hi) | (shifts[:, None] == 0.0)
        return shifts, allowed, np.deg2rad(10.0)

    def frame_costs_from_values(self, values: np.ndarray, torque: bool = True,
                                owner: int | None = None) -> np.ndarray:  # fmt: skip
        """(F,) image terms (and torque) of the objective per frame, at channel values.

        With ``owner`` only the samples on that link's own surface count.
        """
        q = self._quantities(values)
        out = np.zeros(self.n_frames)
        for block in (*self.lum_blocks, self.sil_block):
            scale = self.sil_w if block is self.sil_block else self.lum_scale
            r = scale * self._block_residuals(block, q)
            frames, cols = block[2][0][1], block[2][0][2]
            if owner is not None:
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

    # --- weights ----------------------------------------------------------------------

    def _prior_weights(self, nr: int, nch: int) -> np.ndarray:
        """(nr * nch,) prior residual weights: stiff where the image is not."""
        v0 = self._values(self.x0)
        lum0 = self._lum_residuals(self._quantities(v0))
        kinds = ["position" if (self.link == 0 and c < 3) else "angle" for c in range(nch)]
        spans = np.array(
            [np.ptp(joint_range_deg(DOF_NAMES[d])) if d >= 6 else 360.0 for d in self.ch]
        )
        self.narrow = (spans <= self.s.narrow_range_deg).astype(float)
        stiff = np.zeros(nch)
        for c in range(nch):
            delta = _PROBE[kinds[c]]
            x = self.x0.reshape(nr, nch).copy()
            x[:, c] += delta
            d = self._lum_residuals(self._quantities(self._values(x.ravel()))) - lum0
            stiff[c] = float(d @ d) / delta**2
        w = np.zeros(nch)
        for kind in set(kinds):
            cols = np.array([k == kind for k in kinds])
            h_max = stiff[cols].max()
            # only what the image barely sees is held (a quadratic pull would fight the
            # large corrections a swing needs): full weight below 5 % of the best-seen
            # DOF's stiffness, none above 25 %
            ratio = stiff[cols] / max(h_max, 1e-30)
            gate = np.clip((0.25 - ratio) / 0.2, 0.0, 1.0)
            if kind == "angle" and self.link != 0:
                # hinges with a small anatomical range (a knee's or an elbow's sideways
                # tilt, +-15 degrees) are held too: fitted freely they drift to mimic
                # the large hinges of the same joint
                gate = np.maximum(gate, self.narrow[cols])
            floor = 1e-3 * self.s.beta / _PROBE[kind] ** 2 / 25.0
            w[cols] = self.s.prior * h_max * gate + floor
        self.stiffness = stiff
        per_param = np.sqrt(np.tile(w / nr, nr))
        if self.s.free_keys:
            key_row = (self.rows % 3 == 0) & np.asarray(self.ms.spline.key)[self.rows // 3]
            is_key = key_row[:, None].repeat(nch, 1).ravel()
            sigma = np.array([0.01 * self.s.key_sigma_deg if k == "position" else np.deg2rad(self.s.key_sigma_deg)
                              for k in kinds])  # fmt: skip
            key_w = np.tile(np.sqrt(self.s.beta / nr) / sigma, nr)
            per_param = np.where(is_key, np.maximum(per_param, key_w), per_param)
        return per_param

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
            x, nfev = res.x, int(res.nfev + (res.njev or 0) * (len(self.ch) + 1))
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
            step = np.where(np.arange(n) % len(self.ch) < 3, 0.005, 0.01)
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
        c[np.ix_(self.rows, self.ch)] = x.reshape(len(self.rows), len(self.ch))
        return self.ms.with_spline(self.ms.spline.with_control(c))


def estimate_motion(
    body: Body,
    camera: Camera,
    frames: np.ndarray,
    key_frames: np.ndarray,
    key_qpos: np.ndarray,
    fps: float,
    settings: EstimateSettings | None = None,
    progress: bool = False,
) -> EstimateResult:
    """Estimate the motion of every frame from a video and keyframes.

    Args:
        body: the subject's body.
        camera: the video's camera (its size must be the frames').
        frames: (F, H, W) float luminance of the frames to estimate.
        key_frames: (K,) keyframe numbers in 0 .. F-1, the first 0 and the last F-1.
        key_qpos: (K, 37) keyframe poses.
        fps: frame rate (frames/s).
        settings: how (defaults: the patent method, scipy).
        progress: print one line per level and link on stderr.

    Returns:
        The estimate, the spline it started from and per-link reports.
    """
    s = settings or EstimateSettings()
    start = time.perf_counter()
    n = len(frames)
    keys = np.asarray(key_frames, dtype=np.int64)
    if keys[0] != 0 or keys[-1] != n - 1:
        raise InputError("the first and the last estimated frame must be keyframes")
    ms0 = MotionSpline.from_keyframes(keys, key_qpos).subdivide_every(s.knot_step)
    all_frames = np.arange(n)
    spline_qpos = ms0.qpos(all_frames)
    reports: list[LinkReport] = []
    if s.method == "spline" or n < 3:
        return EstimateResult(spline_qpos, spline_qpos, reports, time.perf_counter() - start, 0, s)
    with BodyRenderer(body, camera, fast=True) as renderer:
        terms = VideoTerms(body, camera, frames, s, renderer)
        ms = ms0
        for p in range(s.passes):
            for level in range(4):
                terms.cache.update(ms.qpos(all_frames))
                for name in links_at_level(level):
                    t0 = time.perf_counter()
                    li = LINK_NAMES.index(name)
                    prob = LinkProblem(terms, s, ms, ms0, li, keys, fps)
                    before = prob.terms(prob.x0)
                    start_x, n_coarse = None, 0
                    if s.coarse_blur_px > 0:
                        # coarse to fine: a blurred image first widens the basin of
                        # attraction (a shank can be 10 pixels off the spline)
                        coarse = LinkProblem(terms, s, ms, ms0, li, keys, fps, coarse=True)
                        start_x, _, _, n_coarse = coarse.solve()
                    x, c0, c1, nfev = prob.solve(start_x)
                    nfev += n_coarse
                    ms = prob.updated(x)
                    rep = LinkReport(level, name, c0, c1, nfev, time.perf_counter() - t0, len(x),
                                     before, prob.terms(x))  # fmt: skip
                    reports.append(rep)
                    if progress:
                        print(f"pass {p + 1} level {level} {name:12s} cost {c0:.4g} -> {c1:.4g} "
                              f"({nfev} evals, {rep.seconds:.1f} s)", file=sys.stderr)  # fmt: skip
        renders = terms.cache.renders
    return EstimateResult(
        ms.qpos(all_frames), spline_qpos, reports, time.perf_counter() - start, renders, s
    )
