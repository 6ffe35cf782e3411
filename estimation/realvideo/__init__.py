"""Real footage: a pose model's landmarks, the person followed, keyframes fitted to them.

The front end that turns a video with no keyframes into the refinement's inputs:
landmarks and masks (:mod:`~estimation.realvideo.landmarks`, behind the small
:class:`~estimation.realvideo.pose_model.PoseModel` interface), left and right kept apart
(:mod:`~estimation.realvideo.sides`), keyframe poses fitted to the landmarks
(:mod:`~estimation.realvideo.keyframe_fit`), a camera guessed when there is no
calibration and the stature from the floor; :mod:`~estimation.realvideo.pipeline`
assembles them.
"""

from estimation.realvideo.keyframe_fit import (
    FITTED_KEY_WEIGHT,
    FitResult,
    FitSettings,
    fit_keyframes,
)
from estimation.realvideo.landmarks import (
    Landmarks,
    extract_landmarks,
    load_landmarks,
    save_landmarks,
)
from estimation.realvideo.people import format_ranges, missing_ranges, parse_person
from estimation.realvideo.pipeline import (
    FLOOR,
    FittedKeyframes,
    KeyframeChoice,
    keyframes_from_landmarks,
    landmark_inputs,
    landmark_targets_and_masks,
)
from estimation.realvideo.sides import landmarks_with_consistent_sides
from estimation.realvideo.stature import scaled_poses, stature_from_floor

__all__ = [
    "FITTED_KEY_WEIGHT",
    "FLOOR",
    "FitResult",
    "FitSettings",
    "FittedKeyframes",
    "KeyframeChoice",
    "Landmarks",
    "extract_landmarks",
    "fit_keyframes",
    "format_ranges",
    "keyframes_from_landmarks",
    "landmark_inputs",
    "landmark_targets_and_masks",
    "landmarks_with_consistent_sides",
    "load_landmarks",
    "missing_ranges",
    "parse_person",
    "save_landmarks",
    "scaled_poses",
    "stature_from_floor",
]
