"""Editing component curves and isolating components."""

from __future__ import annotations

import numpy as np
import pytest

from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_QPOS
from ica.editing import Gain, Offset, Replace, edit_curves, edit_motion, isolate, smooth_window
from ica.model import MotionICA


@pytest.fixture(scope="module")
def ica(walk: Motion) -> MotionICA:
    return MotionICA.fit(walk)


def test_no_edit_gives_the_motion_back(ica: MotionICA, walk: Motion) -> None:
    out = edit_motion(ica, walk, [Gain(1, 1.0), Offset(2, 0.0)])
    assert np.abs(out.qpos - walk.qpos).max() < 1e-10
    assert out.body == walk.body and out.fps == walk.fps


def test_gain_offset_replace_change_only_their_component(ica: MotionICA, walk: Motion) -> None:
    y = ica.transform(walk)
    curve = np.linspace(-1, 1, walk.n_frames)
    edits = [Gain(2, 1.5), Offset(1, 0.25), Replace(3, curve)]
    out = edit_motion(ica, walk, edits)
    y2 = ica.transform(out)
    np.testing.assert_allclose(y2[:, 1], 1.5 * y[:, 1], atol=1e-9)
    np.testing.assert_allclose(y2[:, 0], y[:, 0] + 0.25, atol=1e-9)
    np.testing.assert_allclose(y2[:, 2], curve, atol=1e-9)
    np.testing.assert_allclose(y2[:, 3:], y[:, 3:], atol=1e-9)
    # the residual rides along unchanged
    np.testing.assert_allclose(ica.residual(out), ica.residual(walk), atol=1e-9)
    # the joint-space change is the basis vector times the curve change
    d = out.hinges - walk.hinges
    expect = (
        np.outer(0.5 * y[:, 1], ica.basis[:, 1])
        + 0.25 * ica.basis[:, 0]
        + np.outer(curve - y[:, 2], ica.basis[:, 2])
    )
    np.testing.assert_allclose(d, expect, atol=1e-9)
    # the path and heading are kept from the source
    np.testing.assert_array_equal(out.qpos[:, :HINGE_QPOS], walk.qpos[:, :HINGE_QPOS])


def test_windowed_gain_with_smooth_ramps(ica: MotionICA, walk: Motion) -> None:
    w = smooth_window(100, 40, 60, ramp=10)
    assert np.all(w[40:60] == 1) and np.all(w[:29] == 0) and np.all(w[71:] == 0)
    assert np.all(np.diff(w[29:41]) > 0) and np.all(np.diff(w[59:71]) < 0)
    # no jump anywhere: the steepest step of a 10-frame raised cosine is about pi/2/11
    assert np.abs(np.diff(w)).max() < np.pi / 2 / 11 + 1e-9
    y = ica.transform(walk)
    y2 = edit_curves(ica, y, [Gain(1, 3.0, 40, 60, 10)])
    np.testing.assert_allclose(y2[:, 0], y[:, 0] * (1 + 2 * smooth_window(len(y), 40, 60, 10)))
    hard = smooth_window(100, 40, 60)
    np.testing.assert_array_equal(hard, (np.arange(100) >= 40) & (np.arange(100) < 60))


def test_isolation_sums_to_the_reconstruction(ica: MotionICA, walk: Motion) -> None:
    m = ica.n_components
    iso = np.stack([isolate(ica, walk, k).hinges for k in range(1, m + 1)])
    y = ica.transform(walk)
    mean_motion = y.mean(0) @ ica.basis.T + ica.mean
    recon = ica.inverse_transform(y)
    assert np.abs(iso.sum(0) - (m - 1) * mean_motion - recon).max() < 1e-10
    # one isolated component moves along its basis vector only
    d = iso[0] - mean_motion
    np.testing.assert_allclose(d, np.outer(y[:, 0] - y[:, 0].mean(), ica.basis[:, 0]), atol=1e-10)


def test_edit_errors(ica: MotionICA, walk: Motion) -> None:
    with pytest.raises(InputError, match="out of range"):
        edit_motion(ica, walk, [Gain(ica.n_components + 1, 2.0)])
    with pytest.raises(InputError, match="out of range"):
        isolate(ica, walk, 0)
    with pytest.raises(InputError, match="values"):
        edit_motion(ica, walk, [Replace(1, np.zeros(3))])
    with pytest.raises(InputError, match="start < stop"):
        smooth_window(10, 5, 5)
