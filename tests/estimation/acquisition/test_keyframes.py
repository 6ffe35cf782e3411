"""Keyframes checked against a video."""

from __future__ import annotations

import numpy as np
import pytest

from bodymodel.errors import InputError
from bodymodel.poses import PoseSet, parse_poses
from estimation.acquisition.keyframes import local_frames, validate_keyframes


def _poses(frames: list[int], root: bool = True) -> PoseSet:
    q = np.zeros((len(frames), 37))
    q[:, 3] = 1.0
    return PoseSet(np.array(frames), q, np.full(len(frames), root), np.ones(len(frames)), 30.0)


def test_range_is_first_to_last_keyframe() -> None:
    rng = validate_keyframes(_poses([5, 20, 30]), 40, 30.0)
    assert (rng.start, rng.stop, rng.n_frames, rng.whole_video) == (5, 31, 26, False)
    assert list(local_frames(_poses([5, 20, 30]), rng)) == [0, 15, 25]
    assert validate_keyframes(_poses([0, 39]), 40).whole_video


@pytest.mark.parametrize(
    ("poses", "match"),
    [
        (_poses([0]), "at least two"),
        (_poses([0, 40]), "beyond the last frame"),
        (_poses([0, 10], root=False), "root_position_m"),
    ],
)
def test_bad_keyframes(poses: PoseSet, match: str) -> None:
    with pytest.raises(InputError, match=match):
        validate_keyframes(poses, 40)


def test_rate_must_match_the_video() -> None:
    with pytest.raises(InputError, match="fps"):
        validate_keyframes(_poses([0, 10]), 40, 25.0)


def test_file_errors_name_the_problem() -> None:
    with pytest.raises(InputError, match="unknown hinge 'knee_q_y'"):
        parse_poses({"poses": [{"frame": 0, "joints_deg": {"knee_q_y": 1}}]})
    with pytest.raises(InputError, match="not finite"):
        parse_poses({"poses": [{"frame": 0, "joints_deg": {"knee_l_y": float("nan")}}]})
