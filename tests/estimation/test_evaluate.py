"""Metrics against hand-made errors."""

from __future__ import annotations

import numpy as np
import pytest

from bodymodel.errors import InputError
from estimation.evaluate import evaluate_qpos, hinge_error_deg, hinge_errors_deg
from estimation.synthetic.synth import synthetic_walk


def test_zero_for_the_truth_and_one_degree_for_a_one_degree_offset() -> None:
    q = np.asarray(synthetic_walk(20).qpos)
    m = evaluate_qpos(q, q)
    assert m.hinge_deg == 0 and m.mpjpe_mm == 0 and m.root_mm == 0 and m.accel_mm == 0
    e = q.copy()
    e[:, 7:] += np.deg2rad(1.0)
    e[[0, 19], 7:] = q[[0, 19], 7:]
    m = evaluate_qpos(e, q, key_frames=np.array([0, 19]))
    assert m.frames == 18
    assert m.hinge_deg == pytest.approx(1.0)
    assert m.mpjpe_mm > 0
    e2 = q.copy()
    e2[:, 0] += 0.01
    assert evaluate_qpos(e2, q).root_mm == pytest.approx(10.0)


def test_occluded_links_use_the_true_visibility() -> None:
    q = np.asarray(synthetic_walk(10).qpos)
    e = q.copy()
    e[:, 7 + 21 : 7 + 24] += np.deg2rad(2.0)  # knee_l (shank_l) off by 2 degrees
    vis = np.ones((10, 11))
    vis[3:6, 8] = 0.1  # shank_l hidden in frames 3-5
    m = evaluate_qpos(e, q, visibility=vis)
    assert m.occluded_pairs == 3
    assert m.occluded_deg == pytest.approx(2.0)
    assert m.occluded_by_link == {"shank_l": pytest.approx(2.0)}


def test_frame_count_mismatch() -> None:
    q = np.asarray(synthetic_walk(10).qpos)
    with pytest.raises(InputError, match="frames"):
        evaluate_qpos(q[:5], q)


def test_hinge_errors_go_the_short_way_round_and_are_exact_within_half_a_turn() -> None:
    rng = np.random.default_rng(3)
    truth = np.zeros((50, 37))
    truth[:, 3] = 1.0
    truth[:, 7:] = rng.uniform(-2.0, 2.0, (50, 30))
    est = truth.copy()
    est[:, 7:] += rng.uniform(-np.pi, np.pi, (50, 30))
    # within half a turn the error is |a - b| to the last bit
    assert np.array_equal(hinge_errors_deg(est, truth), np.degrees(np.abs(est[:, 7:] - truth[:, 7:])))
    far = truth.copy()
    far[:, 7] += np.radians(350.0)  # a whole turn less 10 degrees
    far[:, 8] -= np.radians(190.0)
    e = hinge_errors_deg(far, truth)
    assert np.allclose(e[:, 0], 10.0) and np.allclose(e[:, 1], 170.0)
    assert np.allclose(e[:, 2:], 0.0)
    assert hinge_error_deg(far, truth) == pytest.approx(180.0 / 30)
    # the benchmark metrics score with the same function
    m = evaluate_qpos(far, truth)
    assert m.hinge_deg == pytest.approx(180.0 / 30)
