"""MotionICA: whitening, FastICA, reconstruction, order and files."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from sklearn.decomposition import PCA

from bodymodel.anthropometry import BodyParams
from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.skeleton import ROOT_POS, ROOT_QUAT
from ica.model import MotionICA, component_count
from ica.signals import SignalSpec, qpos_to_signals, signals_to_qpos


def sources(n_frames: int = 2000, seed: int = 1) -> np.ndarray:
    """(T, 4) known non-Gaussian sources: sine, square, Laplace, uniform; unit variance."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_frames) / 30.0
    s = np.column_stack([
        np.sin(2 * np.pi * 0.9 * t),
        np.sign(np.sin(2 * np.pi * 0.37 * t + 0.4)),
        rng.laplace(size=n_frames),
        rng.uniform(-1, 1, n_frames),
    ])  # fmt: skip
    return (s - s.mean(0)) / s.std(0)


def mixture(n_signals: int = 30, seed: int = 2) -> tuple[np.ndarray, np.ndarray]:
    s = sources()
    a = np.random.default_rng(seed).normal(scale=0.3, size=(n_signals, s.shape[1]))
    return s @ a.T + 0.1, s


def fastica_eq26(x: np.ndarray, n_iter: int = 500, seed: int = 0) -> np.ndarray:
    """A small fixed-point FastICA from the patent's eq. 26 (g = tanh), symmetric.

    x: (T, m) whitened data. Returns y (T, m) = x W^T.
    """
    m = x.shape[1]
    w = np.random.default_rng(seed).normal(size=(m, m))

    def sym(w: np.ndarray) -> np.ndarray:
        d, e = np.linalg.eigh(w @ w.T)
        return e @ np.diag(d**-0.5) @ e.T @ w

    w = sym(w)
    for _ in range(n_iter):
        u = x @ w.T  # (T, m)
        g, dg = np.tanh(u), 1 - np.tanh(u) ** 2
        w_new = sym(g.T @ x / len(x) - dg.mean(0)[:, None] * w)  # w+ = E{x g} - E{g'} w
        done = np.abs(np.abs(np.einsum("ij,ij->i", w_new, w)) - 1).max() < 1e-10
        w = w_new
        if done:
            break
    return x @ w.T


def best_match(y: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Per source, the best |correlation| with any component (sign and order matched)."""
    c = np.abs(np.corrcoef(y.T, s.T)[: y.shape[1], y.shape[1] :])
    return c.max(axis=0)


def test_recovers_sources_like_the_eq26_reference() -> None:
    x_obs, s = mixture()
    ica = MotionICA.fit_signals(x_obs, variance=0.999)
    assert ica.n_components == 4
    ours = best_match(ica.transform(x_obs), s)
    # the reference on its own whitening
    c = x_obs - x_obs.mean(0)
    d, e = np.linalg.eigh(c.T @ c / len(c))
    top = np.argsort(d)[::-1][:4]
    ref = best_match(fastica_eq26(c @ e[:, top] / np.sqrt(d[top])), s)
    assert ours.min() >= 0.99, ours
    assert ref.min() >= 0.99, ref
    cube = MotionICA.fit_signals(x_obs, n_components=4, fun="cube", algorithm="deflation")
    assert best_match(cube.transform(x_obs), s).min() >= 0.99


def test_whitened_components_and_identities(walk: Motion) -> None:
    ica = MotionICA.fit(walk)
    y = ica.transform(walk)
    m = ica.n_components
    np.testing.assert_allclose(np.cov(y.T, bias=True), np.eye(m), atol=1e-6)
    np.testing.assert_allclose(ica.unmixing @ ica.basis, np.eye(m), atol=1e-10)
    # V = D^-1/2 E^T and A = E D^1/2 W^T, written out
    v = np.diag(ica.eigenvalues[:m] ** -0.5) @ ica.eigenvectors.T
    np.testing.assert_allclose(ica.whitening, v, atol=1e-12)
    np.testing.assert_allclose(ica.unmixing, ica.unmixing_white @ v, atol=1e-10)
    a = ica.eigenvectors @ np.diag(ica.eigenvalues[:m] ** 0.5) @ ica.unmixing_white.T
    np.testing.assert_allclose(ica.basis, a, atol=1e-12)
    # variance explained: |a_i|^2 over the total, summing to the PCA's share of m axes
    theta = qpos_to_signals(walk.qpos, ica.spec)
    total = theta.var(axis=0).sum()
    np.testing.assert_allclose(ica.variance_explained, (ica.basis**2).sum(0) / total, rtol=1e-10)
    pca = PCA().fit(theta)
    np.testing.assert_allclose(
        ica.variance_explained.sum(), pca.explained_variance_ratio_[:m].sum(), rtol=1e-9
    )


def test_reconstruction_exact_with_residual_and_pca_error_without(walk: Motion) -> None:
    ica = MotionICA.fit(walk)
    theta = qpos_to_signals(walk.qpos, ica.spec)
    y = ica.transform(walk)
    back = ica.inverse_transform(y, ica.residual(walk))
    assert np.abs(back - theta).max() < 1e-10
    assert np.abs(ica.reconstruct(walk).qpos - walk.qpos).max() < 1e-10
    # without the residual the error is the PCA truncation error, from scikit-learn's PCA
    pca = PCA(n_components=ica.n_components).fit(theta)
    pca_back = pca.inverse_transform(pca.transform(theta))
    ours = ica.inverse_transform(y)
    assert np.abs(ours - pca_back).max() < 1e-10
    assert np.abs(ours - theta).max() > 1e-3  # the truncation is real


def test_count_from_variance_and_threshold() -> None:
    ev = np.array([5.0, 3.0, 1.0, 0.5, 0.5])
    assert component_count(ev, 0.5) == 1
    assert component_count(ev, 0.8) == 2
    assert component_count(ev, 0.9) == 3
    assert component_count(ev, 1.0) == 5
    for bad in (0.0, -0.1, 1.01, float("nan")):
        with pytest.raises(InputError, match=r"\(0, 1\]"):
            component_count(ev, bad)


def test_stable_order_and_signs_between_seeds() -> None:
    x_obs, _ = mixture()
    a = MotionICA.fit_signals(x_obs, n_components=4, seed=0)
    b = MotionICA.fit_signals(x_obs, n_components=4, seed=7)
    same = MotionICA.fit_signals(x_obs, n_components=4, seed=0)
    np.testing.assert_array_equal(a.basis, same.basis)
    # another seed converges to the same components up to permutation and sign; the
    # order and sign rules make them the same columns
    np.testing.assert_allclose(a.basis, b.basis, atol=1e-4)
    assert np.all(np.diff(a.variance_explained) <= 0)
    peak = a.basis[np.argmax(np.abs(a.basis), axis=0), np.arange(4)]
    assert np.all(peak > 0)


def test_save_load_round_trip(tmp_path, walk: Motion) -> None:
    ica = MotionICA.fit(walk, spec=SignalSpec(root_height=True, root_orientation=True))
    ica.save(tmp_path / "ica.npz")
    back = MotionICA.load(tmp_path / "ica.npz")
    for name in ("mean", "eigenvalues", "basis", "unmixing", "variance_explained", "train_signals"):
        np.testing.assert_array_equal(getattr(back, name), getattr(ica, name))
    assert back.spec == ica.spec and back.body == ica.body and back.fps == ica.fps
    assert back.fun == "tanh" and back.seed == 0
    np.testing.assert_allclose(back.transform(walk), ica.transform(walk), atol=1e-14)


def test_root_signals_round_trip(walk: Motion) -> None:
    spec = SignalSpec(root_height=True, root_orientation=True)
    s = qpos_to_signals(walk.qpos, spec)
    assert s.shape == (walk.n_frames, 33)
    np.testing.assert_allclose(s[:, 30], walk.qpos[:, 2])
    # a base with the heading only and another height: tilt and height come from the signals
    base = np.array(walk.qpos)
    yaw = Rotation.from_quat(walk.qpos[:, ROOT_QUAT], scalar_first=True).as_euler("ZYX")[:, 0]
    base[:, ROOT_QUAT] = Rotation.from_euler("Z", yaw[:, None]).as_quat(scalar_first=True)
    base[:, 2] = 0.0
    q = signals_to_qpos(s, base, spec)
    np.testing.assert_allclose(q[:, ROOT_POS], walk.qpos[:, ROOT_POS], atol=1e-12)
    np.testing.assert_allclose(
        np.abs(np.einsum("ij,ij->i", q[:, ROOT_QUAT], walk.qpos[:, ROOT_QUAT])), 1, atol=1e-12
    )
    ica = MotionICA.fit(walk, spec=spec)
    assert np.abs(ica.reconstruct(walk).qpos - walk.qpos).max() < 1e-10


def test_bad_inputs(walk: Motion) -> None:
    with pytest.raises(InputError, match="more than the 30 signals"):
        MotionICA.fit(walk, n_components=31)
    with pytest.raises(InputError, match="fewer than the 30 signals"):
        MotionICA.fit(walk.frames(0, 20))
    with pytest.raises(InputError, match=r"\(0, 1\]"):
        MotionICA.fit(walk, variance=1.5)
    x = np.random.default_rng(0).normal(size=(100, 5))
    x[3, 2] = np.nan
    with pytest.raises(InputError, match="non-finite"):
        MotionICA.fit_signals(x)
    ica = MotionICA.fit(walk)
    other = Motion(walk.qpos, walk.fps, BodyParams(1.6, 55.0, "female"))
    with pytest.raises(InputError, match="another body"):
        ica.transform(other)
    with pytest.raises(InputError, match="another body"):
        MotionICA.fit([walk, other])
    with pytest.raises(InputError, match="out of range"):
        ica.component_index(ica.n_components + 1)
    with pytest.raises(InputError, match="out of range"):
        ica.component_index(0)
