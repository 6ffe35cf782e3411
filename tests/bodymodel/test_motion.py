"""The Motion value: validation, read-only arrays, resampling."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGES, ROOT_QUAT


def walk_like(t: int = 40, fps: float = 30.0) -> Motion:
    time = np.arange(t) / fps
    q = np.zeros((t, 37))
    q[:, 0] = 1.2 * time
    q[:, 2] = 0.93 + 0.02 * np.sin(4 * np.pi * time)
    q[:, ROOT_QUAT] = Rotation.from_euler("z", 0.3 * time[:, None]).as_quat(scalar_first=True)
    q[:, HINGES] = 0.4 * np.sin(2 * np.pi * time[:, None] + np.arange(30)[None] * 0.2)
    return Motion(q, fps)


def test_arrays_are_read_only_copies() -> None:
    q = walk_like().qpos.copy()
    m = Motion(q, 30)
    q[0, 0] = 99.0
    assert m.qpos[0, 0] != 99.0
    with pytest.raises(ValueError):
        m.qpos[0, 0] = 1.0


@pytest.mark.parametrize(
    "mutate, match",
    [
        (lambda q: q[:, :30], "shape"),
        (lambda q: np.where(np.arange(37) == 10, np.nan, q), "non-finite"),
        (lambda q: q * np.where(np.arange(37) == 3, 2.0, 1.0), "not unit"),
    ],
)
def test_validation(mutate, match: str) -> None:
    with pytest.raises(InputError, match=match):
        Motion(mutate(walk_like().qpos.copy()), 30)
    with pytest.raises(InputError, match="fps"):
        Motion(walk_like().qpos, 0.0)


def test_from_qpos_normalises_and_makes_quaternion_sign_continuous() -> None:
    q = walk_like().qpos.copy()
    q[5:, ROOT_QUAT] *= -2.0
    m = Motion.from_qpos(q, 30)
    np.testing.assert_allclose(np.linalg.norm(m.root_quat, axis=1), 1.0)
    assert (np.einsum("ij,ij->i", m.root_quat[1:], m.root_quat[:-1]) > 0).all()


def test_resample_keeps_samples_and_interpolates_smoothly() -> None:
    m = walk_like(61, 30.0)
    up = m.resample(120.0)
    assert up.n_frames == 241 and up.fps == 120.0
    # every 4th frame of the 120 Hz motion is an original sample
    np.testing.assert_allclose(up.qpos[::4, HINGES], m.qpos[:, HINGES], atol=1e-12)
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", up.root_quat[::4], m.root_quat)),
                               1.0, atol=1e-12)  # fmt: skip
    # in between, close to the analytic curve
    t = up.times
    truth = 0.4 * np.sin(2 * np.pi * t[:, None] + np.arange(30)[None] * 0.2)
    assert np.abs(up.hinges - truth).max() < 2e-3
    down = up.resample(30.0)
    np.testing.assert_allclose(down.qpos, m.qpos, atol=1e-9)
