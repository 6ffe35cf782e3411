"""Video to motion: acquisition, the real-footage front end, the refinement, evaluation.

- :mod:`estimation.acquisition`: the frames to estimate and the keyframes;
- :mod:`estimation.realvideo`: landmarks of a pose model, keyframes fitted to them;
- :mod:`estimation.refine`: the patent's spline and level-by-level refinement;
- :mod:`estimation.synthetic`: test videos and motions with known answers;
- :mod:`estimation.body_points`, :mod:`estimation.evaluate`: what they share.
"""

from estimation.evaluate import (
    Metrics,
    evaluate_files,
    evaluate_qpos,
    hinge_error_deg,
    hinge_errors_deg,
)
from estimation.refine import EstimateResult, EstimateSettings, estimate_motion

__all__ = [
    "EstimateResult",
    "EstimateSettings",
    "Metrics",
    "estimate_motion",
    "evaluate_files",
    "evaluate_qpos",
    "hinge_error_deg",
    "hinge_errors_deg",
]
