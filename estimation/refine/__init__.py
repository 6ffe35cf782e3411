"""The patent's estimation: splines through the keyframes, refined link level by link level.

:func:`estimate_motion` is the whole of it: the Hermite spline through the keyframes
(:mod:`~estimation.refine.splines`), then each link's control values moved to minimise
its objective (:mod:`~estimation.refine.terms`: joint torques, luminance and the other
terms), level by level (:mod:`~estimation.refine.optimizer`), and the self-check
(:mod:`~estimation.refine.self_check`).
"""

from estimation.refine.optimizer import blend_links, estimate_motion, refine_from
from estimation.refine.results import EstimateResult, LinkReport
from estimation.refine.self_check import SelfCheck
from estimation.refine.settings import METHODS, OPTIMIZERS, EstimateSettings
from estimation.refine.splines import BezierSpline, MotionSpline
from estimation.refine.terms.landmark import LandmarkTargets

__all__ = [
    "METHODS",
    "OPTIMIZERS",
    "BezierSpline",
    "EstimateResult",
    "EstimateSettings",
    "LandmarkTargets",
    "LinkReport",
    "MotionSpline",
    "SelfCheck",
    "blend_links",
    "estimate_motion",
    "refine_from",
]
