"""Which frames to make keyframes of: every K, a list, or the motion's extremes.

The patent's animator marks keyframes at characteristic frames: where a limb turns back,
where the body is furthest from the straight line between the poses around it.
:func:`auto_keyframes` finds those in the 2D landmarks by curve simplification: it
starts from the first and the last detected frame and adds, again and again, the frame
whose pose lies furthest from the linear interpolation between the keyframes chosen
around it (the Ramer-Douglas-Peucker idea, in the space of poses). The pose of a frame
is its landmarks relative to the hips' midpoint and divided by the trunk's length, so a
person walking across the image or towards the camera does not count as motion; only
confident landmarks count.
"""

from __future__ import annotations

import itertools

import numpy as np

from bodymodel.errors import InputError

_HIPS = (23, 24)
_SHOULDERS = (11, 12)
_BODY = (11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28)  # arms and legs


def pose_features(landmarks: np.ndarray, confidence: np.ndarray, min_confidence: float = 0.3
                  ) -> np.ndarray:  # fmt: skip
    """(F, 24) normalised 2D pose per frame (NaN where a landmark is not confident).

    Args:
        landmarks: (F, 33, 2) pixels.
        confidence: (F, 33) in [0, 1].
        min_confidence: below it a landmark is NaN.
    """
    lm = np.asarray(landmarks, dtype=np.float64)
    c = np.nan_to_num(np.asarray(confidence, dtype=np.float64), nan=0.0)
    hips = lm[:, _HIPS].mean(1)
    trunk = np.linalg.norm(lm[:, _SHOULDERS].mean(1) - hips, axis=1)
    rel = (lm[:, _BODY] - hips[:, None]) / np.maximum(trunk, 1e-6)[:, None, None]
    rel[c[:, _BODY] < min_confidence] = np.nan
    return rel.reshape(len(lm), -1)


def auto_keyframes(landmarks: np.ndarray, confidence: np.ndarray, detected: np.ndarray,
                   n: int) -> np.ndarray:  # fmt: skip
    """``n`` characteristic frames: the first and the last detected one and the extremes.

    Args:
        landmarks: (F, 33, 2) pixels.
        confidence: (F, 33).
        detected: (F,) bool, frames with the person.
        n: how many keyframes (at least 2).

    Returns:
        (n,) increasing frame numbers, all detected.

    Raises:
        InputError: for ``n < 2`` or fewer than ``n`` detected frames.
    """
    ok = np.flatnonzero(np.asarray(detected, bool))
    if n < 2:
        raise InputError(f"--auto needs at least 2 keyframes, got {n}")
    if len(ok) < n:
        raise InputError(f"the person is found in {len(ok)} frames, fewer than {n} keyframes")
    feat = pose_features(landmarks, confidence)[ok]
    chosen = [0, len(ok) - 1]
    while len(chosen) < n:
        chosen.sort()
        best, best_err = -1, -1.0
        for a, b in itertools.pairwise(chosen):
            if b - a < 2:
                continue
            t = (ok[a + 1 : b] - ok[a]) / (ok[b] - ok[a])
            line = feat[a] + t[:, None] * (feat[b] - feat[a])
            d = feat[a + 1 : b] - line
            err = np.sqrt(np.nanmean(d**2, axis=1)) if d.size else np.zeros(0)
            err = np.nan_to_num(err, nan=0.0)
            if len(err) and err.max() > best_err:
                best, best_err = a + 1 + int(np.argmax(err)), float(err.max())
        if best < 0:
            break  # every frame already a keyframe
        chosen.append(best)
    return ok[np.sort(chosen)]


def every_keyframes(detected: np.ndarray, every: int) -> np.ndarray:
    """Every ``every`` frames from the first detected one to the last, each moved to the
    nearest detected frame (duplicates dropped)."""
    ok = np.flatnonzero(np.asarray(detected, bool))
    if every < 1:
        raise InputError(f"--every must be >= 1, got {every}")
    if len(ok) < 2:
        raise InputError(f"the person is found in {len(ok)} frames; keyframes need 2")
    want = [*range(int(ok[0]), int(ok[-1]), every), int(ok[-1])]
    near = [int(ok[np.argmin(np.abs(ok - f))]) for f in want]
    return np.unique(near)


def listed_keyframes(detected: np.ndarray, frames: list[int]) -> np.ndarray:
    """The frames given, checked: inside the video, increasing, with the person in view."""
    det = np.asarray(detected, bool)
    f = np.asarray(frames, dtype=np.int64)
    if len(f) < 2:
        raise InputError("--frames needs at least two frames")
    if np.any(np.diff(f) <= 0):
        raise InputError("--frames must be strictly increasing")
    bad = f[(f < 0) | (f >= len(det))]
    if len(bad):
        raise InputError(f"--frames {bad[0]} is outside the video's {len(det)} frames "
                         f"(0..{len(det) - 1})")  # fmt: skip
    lost = f[~det[f]]
    if len(lost):
        raise InputError(f"nobody was detected at frame {lost[0]}: choose another")
    return f
