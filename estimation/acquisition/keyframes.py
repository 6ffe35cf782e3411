"""Keyframes for estimation: a :class:`bodymodel.poses.PoseSet` checked against a video.

The file format is the pose file of :mod:`bodymodel.poses` (hinge angles in degrees by
name, missing hinges zero, root position in metres and orientation). Estimation adds:

- at least two keyframes, every one with a root position;
- every keyframe inside the video (frame < number of frames);
- the estimated range runs from the first to the last keyframe. When those are not the
  video's first and last frames, the frames outside are *not* estimated: the estimate
  covers ``first..last`` and records ``start_frame`` (what :func:`estimated_range` says
  and the command prints). Extrapolating a spline past its last key would be a guess.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bodymodel.errors import InputError
from bodymodel.poses import PoseSet


@dataclass(frozen=True)
class KeyframeRange:
    """The frames an estimate covers.

    Attributes:
        start: first estimated frame of the video (the first keyframe).
        stop: one past the last estimated frame (the last keyframe + 1).
        n_video: frames in the video.
    """

    start: int
    stop: int
    n_video: int

    @property
    def n_frames(self) -> int:
        return self.stop - self.start

    @property
    def whole_video(self) -> bool:
        return self.start == 0 and self.stop == self.n_video


def validate_keyframes(poses: PoseSet, n_frames: int, fps: float | None = None) -> KeyframeRange:
    """Check keyframes against a video of ``n_frames`` frames; return the estimated range.

    Names, finiteness and increasing frame numbers are checked when the file is read
    (:func:`bodymodel.poses.parse_poses`); this adds what estimation needs.

    Raises:
        InputError: fewer than two keyframes, one beyond the last frame, one without a
            root position, or a frame rate that differs from the video's.
    """
    if len(poses) < 2:
        raise InputError(
            f"keyframes: need at least two (the first and the last frame to estimate), got {len(poses)}"
        )
    poses.check_frames(n_frames)
    poses.require_root()
    if fps is not None and poses.fps is not None and abs(poses.fps - fps) > 1e-3 * fps:
        raise InputError(f"keyframes are for {poses.fps:g} fps but the video runs at {fps:g} fps")
    return KeyframeRange(int(poses.frames[0]), int(poses.frames[-1]) + 1, int(n_frames))


def local_frames(poses: PoseSet, rng: KeyframeRange) -> np.ndarray:
    """(K,) keyframe numbers relative to the start of the estimated range."""
    return np.asarray(poses.frames, dtype=np.int64) - rng.start
