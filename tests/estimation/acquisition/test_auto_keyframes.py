"""Keyframe choice: the extremes of a motion, every K frames, a checked list."""

from __future__ import annotations

import numpy as np
import pytest

from bodymodel.errors import InputError
from estimation.acquisition.auto_keyframes import auto_keyframes, every_keyframes, listed_keyframes


def _swinging_arm(n: int = 61, drift: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Landmarks (n, 33, 2) of a standing figure whose left wrist swings as sin(2 pi t/30);
    the whole figure drifts across the image by ``drift`` pixels per frame."""
    lm = np.zeros((n, 33, 2))
    lm[:, 11], lm[:, 12] = [90, 100], [110, 100]  # shoulders
    lm[:, 23], lm[:, 24] = [95, 160], [105, 160]  # hips
    lm[:, [13, 14, 25, 26, 27, 28, 15, 16]] = [[85, 130], [115, 130], [95, 200], [105, 200],
                                                [95, 240], [105, 240], [85, 160], [115, 160]]  # fmt: skip
    t = np.arange(n)
    lm[:, 15, 0] = 85 + 40 * np.sin(2 * np.pi * t / 30)
    lm += drift * t[:, None, None] * np.array([1.0, 0.0])
    return lm, np.ones((n, 33))


def test_auto_picks_the_turning_points() -> None:
    lm, conf = _swinging_arm(drift=3.0)  # moving across the image does not count
    keys = auto_keyframes(lm, conf, np.ones(len(lm), bool), 6)
    assert keys[0] == 0 and keys[-1] == 60
    # the wrist turns back at t = 7.5, 22.5, 37.5, 52.5
    inner = np.sort(keys[1:-1])
    assert np.all(np.abs(inner - np.array([7.5, 22.5, 37.5, 52.5])) <= 1.5), keys


def test_auto_skips_frames_without_the_person() -> None:
    lm, conf = _swinging_arm()
    det = np.ones(len(lm), bool)
    det[[0, 1, 21, 22, 23, 60]] = False
    keys = auto_keyframes(lm, conf, det, 5)
    assert det[keys].all() and keys[0] == 2 and keys[-1] == 59
    with pytest.raises(InputError, match="fewer than 70 keyframes"):
        auto_keyframes(lm, conf, det, 70)


def test_every_and_listed() -> None:
    det = np.ones(31, bool)
    assert every_keyframes(det, 10).tolist() == [0, 10, 20, 30]
    det[10] = False
    assert every_keyframes(det, 10).tolist() == [0, 9, 20, 30]  # the nearest with the person
    assert listed_keyframes(det, [0, 5, 30]).tolist() == [0, 5, 30]
    for frames, msg in (([0, 31], "outside the video's 31 frames"), ([0, 10, 20], "frame 10"),
                        ([5, 3], "strictly increasing"), ([4], "at least two")):  # fmt: skip
        with pytest.raises(InputError, match=msg):
            listed_keyframes(det, frames)


def test_a_one_frame_slip_of_the_model_is_not_an_extreme() -> None:
    """A wrist thrown 200 px for one frame (a swap, a lost limb) is the furthest pose of
    all; the running median keeps it from being a keyframe, and the keyframes stay half
    a mean spacing apart."""
    lm, conf = _swinging_arm()
    lm[40, 15] += [200.0, 0.0]
    det = np.ones(len(lm), bool)
    raw = auto_keyframes(lm, conf, det, 6, smooth=1, min_gap=0.0)
    assert 40 in raw
    keys = auto_keyframes(lm, conf, det, 6)
    assert 40 not in keys
    assert np.all(np.abs(np.sort(keys[1:-1]) - np.array([7.5, 22.5, 37.5, 52.5])) <= 1.5), keys
    assert np.diff(keys).min() >= 0.5 * 60 / 5
