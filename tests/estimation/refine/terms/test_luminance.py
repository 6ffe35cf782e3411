"""Eq. 14 (both forms), the reference keyframes and the robust loss against hand-made values."""

from __future__ import annotations

import numpy as np

import estimation.refine.terms.luminance as luminance
from estimation.refine.terms.luminance import robust_residuals, robust_slope


def test_region_form_compares_mean_luminance_between_frames() -> None:
    vals = np.array([[1.0, 3.0, 5.0], [2.0, 2.0, 9.0]])
    vis = np.array([[True, True, False], [True, False, False]])
    assert np.allclose(luminance.region_means(vals, vis), [2.0, 2.0])
    assert luminance.d_k_region(vals, vis) == 0.0
    vis2 = np.array([[True, True, True], [True, True, True]])
    assert np.isclose(luminance.d_k_region(vals, vis2), (13 / 3 - 3) ** 2)


def test_pixel_form_counts_points_seen_in_both_frames() -> None:
    vals = np.array([[1.0, 2.0]])
    ref = np.array([[0.5, 0.0]])
    assert (
        luminance.d_k_pixel(vals, np.array([[True, True]]), ref, np.array([[True, False]])) == 0.25
    )


def test_reference_frames_bracket_and_weigh() -> None:
    a, b, w = luminance.reference_frames(11, np.array([0, 4, 10]))
    assert list(a[[0, 3, 4, 7, 10]]) == [0, 0, 4, 4, 4]
    assert list(b[[0, 3, 4, 7, 10]]) == [4, 4, 10, 10, 10]
    assert np.allclose(w[[0, 2, 4, 7, 10]], [0, 0.5, 0, 0.5, 1.0])


def test_robust_residuals_are_squares_near_zero_and_distances_far_out() -> None:
    c = 0.5
    small = np.array([-1e-3, 2e-3])
    assert np.allclose(robust_residuals(small, c), small, rtol=1e-5)
    big = np.array([-50.0, 80.0])
    sq = robust_residuals(big, c) ** 2
    assert np.allclose(sq, 2 * c * np.abs(big) - 2 * c * c, rtol=0.02)
    assert np.all(np.sign(robust_residuals(big, c)) == np.sign(big))
    r = np.linspace(-3, 3, 13)
    h = 1e-6
    fd = (robust_residuals(r + h, c) - robust_residuals(r - h, c)) / (2 * h)
    assert np.allclose(robust_slope(r, c), fd, atol=1e-4)
