"""Acquisition (the patent's part 10 and the keyframe setting): the frames to estimate
and the keyframes, from a file or chosen automatically from the landmarks."""

from estimation.acquisition.auto_keyframes import auto_keyframes, every_keyframes, listed_keyframes
from estimation.acquisition.frames import EstimationFrames, read_frames
from estimation.acquisition.keyframes import KeyframeRange, local_frames, validate_keyframes

__all__ = [
    "EstimationFrames",
    "KeyframeRange",
    "auto_keyframes",
    "every_keyframes",
    "listed_keyframes",
    "local_frames",
    "read_frames",
    "validate_keyframes",
]
