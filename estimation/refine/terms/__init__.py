"""The terms of each link's objective, one module each behind one interface.

:mod:`~estimation.refine.terms.term` defines the interface (an image term's residual
blocks over per-frame quantities); :class:`~estimation.refine.link_problem.LinkProblem`
only adds the terms up, in this order: luminance (eq. 14), silhouette, cover, landmarks
and bone directions, torque (eq. 13), the prior towards the spline and the root's depth
prior. :mod:`~estimation.refine.terms.shading` turns brightness into albedo for the
luminance term.
"""

from estimation.refine.terms.cover import CoverTerm, cover_term
from estimation.refine.terms.landmark import (
    DirectionTerm,
    LandmarkTargets,
    LandmarkTerm,
    landmark_terms,
)
from estimation.refine.terms.luminance import LuminanceTerm
from estimation.refine.terms.prior import DepthPrior, PriorTerm, prior_weights
from estimation.refine.terms.shading import Shading, fit_shading
from estimation.refine.terms.silhouette import SilhouetteTerm
from estimation.refine.terms.term import Block, ImageTerm, LinkView
from estimation.refine.terms.torque import TorqueTerm, joint_torques, tau_k

__all__ = [
    "Block",
    "CoverTerm",
    "DepthPrior",
    "DirectionTerm",
    "ImageTerm",
    "LandmarkTargets",
    "LandmarkTerm",
    "LinkView",
    "LuminanceTerm",
    "PriorTerm",
    "Shading",
    "SilhouetteTerm",
    "TorqueTerm",
    "cover_term",
    "fit_shading",
    "joint_torques",
    "landmark_terms",
    "prior_weights",
    "tau_k",
]
