"""How to estimate: :class:`EstimateSettings`, every choice of the method (weights, the
search's ranges in degrees and metres, sample counts, blur in pixels), frozen and checked
on creation. ``METHODS`` and ``OPTIMIZERS`` name the allowed ``method`` and ``optimizer``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from bodymodel.errors import InputError
from bodymodel.skeleton import LINK_NAMES
from estimation.refine.self_check import TRUST_UNITS, TRUST_WEIGHTS, TRUST_Z

METHODS = ("spline", "luminance", "patent")
LUMINANCE_FORMS = ("region", "pixel")
"""Eq. 14's two forms (:mod:`estimation.refine.terms.luminance`)."""
REFERENCES = ("keyframe", "previous", "both")
"""What the ``pixel`` form compares a frame with."""
OPTIMIZERS = ("scipy", "nlopt")


@dataclass(frozen=True)
class EstimateSettings:
    """How to estimate. Every field is checked on creation.

    The estimator's defaults were chosen on the walk and the run and their variants (the
    tuned rows of ``python -m benchmarks.synthetic_video``); the ``landmark_`` defaults
    on Pose2Sim's cam01 (``python -m benchmarks.real_video``). docs/benchmarks.md gives
    the figures, CHANGELOG.md each change.

    Attributes:
        method: ``spline`` (the initial estimate alone), ``luminance`` (alpha = 0) or
            ``patent`` (torque plus luminance).
        luminance: ``pixel`` or ``region`` (eq. 14's two forms,
            :mod:`estimation.refine.terms.luminance`).
        reference: for ``pixel``: ``keyframe`` (template at the bracketing keyframes),
            ``previous`` (frame f-1) or ``both``.
        optimizer: ``scipy`` (least_squares, trf) or ``nlopt`` (BOBYQA).
        fixed_base: the patent's fixed base for the torques.
        alpha: weight of the torque term (its share at the start of a solve).
        beta: weight of the luminance term (its share at the start).
        silhouette: weight of the silhouette term (cost of a link entirely off the
            silhouette, in the units where the luminance term starts at ``beta``).
        luminance_robust: the luminance residuals' robust loss (pseudo-Huber) at this
            many robust standard deviations of the start's residuals; 0: plain squares.
        spline_links: links that keep the spline (not refined) when there are no
            landmarks: at 320x240 the image alone says too little of the torso's bend
            and the head's turn.
        landmark_spline_links: the same when there are landmarks (which see the
            shoulders, hips and face): none.
        cover: weight of the cover term (:mod:`estimation.refine.terms.cover`: the
            person's pixels a link should cover and does not pay their distance to it),
            in the silhouette's units; 0 leaves it out.
        landmark_cover: the cover term's weight when there are landmarks (0: off).
        cover_pixels: the most silhouette pixels per frame the cover term draws.
        prior: strength of the sensitivity-weighted prior towards the spline
            (:mod:`estimation.refine.terms.prior`).
        depth_prior: weight of the root depth prior (cost of a 2 cm mean depth drift).
        narrow_range_deg: hinges whose anatomical range is at most this wide (knee and
            elbow sideways tilt) get the full prior whatever the image says.
        held_range_deg: without landmarks, hinges whose anatomical range is at most
            this wide keep their spline (left out of the solve, which costs them
            nothing): at 80, the knees' and elbows' sideways tilts, the knees' twists
            and the hips' abduction, which a 320x240 image cannot tell from the large
            hinges of the same joint.
        landmark_held_range_deg: the same with landmarks (0 holds none: the landmarks
            see the knees and hips).
        knot_step: largest knot spacing after subdivision (frames).
        max_iter: iterations (function evaluations) per link solve.
        passes: sweeps over all levels.
        max_samples: surface samples per link solve (the root's: over the trunk).
        blur_px: Gaussian blur of the frames (pixels, sigma) for smoother costs.
        min_cos: drop samples seen at a grazing angle (normal to camera cosine below
            this): their pixels mix the link with what lies behind it.
        move_px: re-render a frame when its pose moved this far on the image (pixels).
        search: before the local solve, search shifts of the flexion (the root's
            rotation and position) frame by frame and fit the spline to a smooth path
            through the best (:func:`estimation.refine.search.search`).
        search_deg: the largest shift searched (deg), within the hinge's anatomical
            range.
        search_root_deg: the largest shift of the root's rotation searched (deg).
        search_root_m: the largest shift of the root's position searched (m), across
            the optical axis.
        search_step_deg: the grid step of the search (deg; 0.35 times for the root).
        search_smooth: weight of the path's smoothness in the search (per 10 deg).
        shading: compare the samples' albedo instead of their brightness: their
            brightness divided by the scene's shading of their normals, fitted at the
            keyframes (:mod:`estimation.refine.terms.shading`); used only where a fit on
            half of the links predicts the other half's brightness change between
            keyframes (with exact keyframes, not with noisy ones). Off by default: with
            exact keyframes it helped some clips and hurt others (docs/benchmarks.md).
        free_keys: let keyframe values move (with a prior of ``key_sigma_deg``) when the
            keyframes are not trusted; by default they stay exactly as given.
        key_sigma_deg: standard deviation of that prior (deg; cm for root positions).
        self_check: hold out inner keyframes in two folds, estimate without them, and
            choose per hinge between the spline and the refinement from the error at
            the held-out frames (:mod:`estimation.refine.self_check`); about three
            times the work.
        trust_weights: the blends between spline (0) and refinement (1) the self-check
            chooses from, per unit; it must offer 0.
        trust_z: how sure the self-check must be before it moves a unit from the
            spline: the refinement's mean gain at the held-out keyframes must exceed
            this many standard errors (0: the least error decides).
        trust_per: what the self-check chooses a weight for: ``"hinge"`` (each hinge
            alone, and the pelvis) or ``"link"`` (each link's hinges together).
        trust_veto: keep the spline for every unit when the self-check's cross-fitted
            estimate (each fold scored with the choices of the other) is not better
            than the spline at the held-out keyframes.
        landmark_weight: weight of the 2D landmark term when landmarks are given
            (:mod:`estimation.refine.terms.landmark`; 0 leaves them out); 0.3 gives
            better hinge angles on clean synthetic video, 3 better joint positions on
            real footage.
        landmark_sigma: one unit of landmark error, as a share of the person's height in
            the image.
        landmark_cap: where a landmark's error saturates (units of ``landmark_sigma``).
        landmark_direction_weight: weight of the 3D landmarks' bone directions when the
            landmarks have them (0 leaves them out).
        landmark_direction_sigma: one unit of direction error (unit-vector difference;
            0.2 is about 11 degrees).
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
    spline_links: tuple[str, ...] = ("torso", "head")
    landmark_spline_links: tuple[str, ...] = ()
    cover: float = 1.0
    landmark_cover: float = 0.0
    luminance_robust: float = 1.0
    cover_pixels: int = 48
    prior: float = 0.5
    depth_prior: float = 1.0
    narrow_range_deg: float = 40.0
    held_range_deg: float = 80.0
    landmark_held_range_deg: float = 0.0
    knot_step: int = 5
    max_iter: int = 10
    passes: int = 1
    max_samples: int = 500
    blur_px: float = 1.0
    min_cos: float = 0.35
    move_px: float = 1.0
    search: bool = True
    search_deg: float = 150.0
    search_root_deg: float = 24.5
    search_root_m: float = 0.15
    search_step_deg: float = 5.0
    search_smooth: float = 0.1
    shading: bool = False
    free_keys: bool = False
    key_sigma_deg: float = 3.0
    self_check: bool = True
    trust_weights: tuple[float, ...] = TRUST_WEIGHTS
    trust_z: float = TRUST_Z
    trust_veto: bool = True
    trust_per: str = "hinge"
    landmark_weight: float = 3.0
    landmark_sigma: float = 0.02
    landmark_cap: float = 3.0
    landmark_direction_weight: float = 3.0
    landmark_direction_sigma: float = 0.2
    seed: int = 0

    def __post_init__(self) -> None:
        checks = (("method", METHODS), ("luminance", LUMINANCE_FORMS),
                  ("reference", REFERENCES), ("optimizer", OPTIMIZERS),
                  ("trust_per", TRUST_UNITS))  # fmt: skip
        for name, allowed in checks:
            if getattr(self, name) not in allowed:
                raise InputError(
                    f"{name} must be one of {', '.join(allowed)}, got {getattr(self, name)!r}"
                )
        for name in ("alpha", "beta", "silhouette", "cover", "landmark_cover", "luminance_robust", "prior",
                     "depth_prior", "held_range_deg", "landmark_held_range_deg", "blur_px", "move_px", "search_deg", "search_root_deg",
                     "search_root_m", "search_smooth", "trust_z", "landmark_weight",
                     "landmark_direction_weight"):  # fmt: skip
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise InputError(f"{name} must be a number >= 0, got {v}")
        tw = tuple(float(w) for w in self.trust_weights)
        if 0.0 not in tw or not all(0.0 <= w <= 1.0 for w in tw):
            raise InputError(f"trust_weights must lie in 0..1 and include 0, got {tw}")
        object.__setattr__(self, "trust_weights", tw)
        for name in ("spline_links", "landmark_spline_links"):
            kept = tuple(str(n) for n in getattr(self, name))
            unknown = [n for n in kept if n not in LINK_NAMES]
            if unknown:
                raise InputError(f"{name}: no link named {', '.join(unknown)} "
                                 f"(links: {', '.join(LINK_NAMES)})")  # fmt: skip
            object.__setattr__(self, name, kept)
        for name in ("landmark_sigma", "landmark_cap", "landmark_direction_sigma"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise InputError(f"{name} must be > 0, got {getattr(self, name)}")
        if not (np.isfinite(self.search_step_deg) and self.search_step_deg > 0):
            raise InputError(f"search_step_deg must be > 0, got {self.search_step_deg}")
        if self.knot_step < 1 or self.max_iter < 1 or self.passes < 1 or self.max_samples < 10:
            raise InputError("knot_step, max_iter, passes must be >= 1 and max_samples >= 10")
        if self.cover_pixels < 1:
            raise InputError(f"cover_pixels must be >= 1, got {self.cover_pixels}")

    def for_input(self, landmarks: bool) -> EstimateSettings:
        """The settings a run uses: with ``landmarks``, each ``landmark_`` variant in the
        place of its plain setting (``spline_links``, ``held_range_deg``, ``cover``),
        so that the solve reads one field for each; without them, these settings."""
        if not landmarks:
            return self
        return replace(self, spline_links=self.landmark_spline_links,
                       held_range_deg=self.landmark_held_range_deg, cover=self.landmark_cover)  # fmt: skip
