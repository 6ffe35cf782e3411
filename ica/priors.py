"""One temporal prior per independent component, learned from the example motion.

Independence of the components is what allows a prior per component: their joint
density is the product of their marginals, so each curve can be in-betweened alone.

The prior of component i is a Gaussian process with two parts:

- a stationary part, sigma_i^2 Matern_5/2(l_i) (plus white noise while fitting), whose
  amplitude and time scale are fitted by scikit-learn's ``GaussianProcessRegressor``
  (maximum marginal likelihood) to that component's curve on the training motion;
- a Wiener process started at the first keyframe (plus a constant level), whose
  posterior mean through keyframes is the straight line between them: the plain
  in-between the prior falls back to where it knows nothing.

The Wiener part's rate beta_i is the "how much do I know" dial: beta -> infinity gives
straight lines, beta = 0 the stationary GP alone (which sags back to the mean between
keyframes far apart compared with l_i, which no in-between should do). beta_i is
chosen per component and per keyframe spacing by cross-validation on the training
curve itself: keyframes every ``gap`` frames are laid on it at two phases, and the beta
of a small grid (lines included) whose in-between is closest to the held-out frames
wins. Conditioning uses no noise (a 1e-9 relative jitter), so keyframes are met.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

from ica.model import MotionICA

_MAX_WINDOWS = 2
_WINDOW_FRAMES = 120
_BETA_GRID = (0.0, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, np.inf)
"""Wiener rates in units of sigma^2 per gap; inf is the straight line."""
_JITTER = 1e-9


@dataclass(frozen=True)
class ComponentPrior:
    """The learned stationary part of one component's prior.

    Attributes:
        amplitude: sigma^2, variance of the stationary part (component units^2).
        length_s: Matern length scale l (s).
        noise: white-noise variance fitted on the training curve (component units^2);
            not used when conditioning on keyframes.
    """

    amplitude: float
    length_s: float
    noise: float


def _windows(lengths: np.ndarray) -> list[tuple[int, int]]:
    """Up to ``_MAX_WINDOWS`` evenly spread frame windows (start, stop) over the segments.

    Full-rate windows keep the fine time scales that in-betweening at small spacings
    needs, at a cost of (3 x 150)^3 per likelihood evaluation instead of T^3.
    """
    out: list[tuple[int, int]] = []
    start = 0
    segs = []
    for n in lengths:
        segs.append((start, start + int(n)))
        start += int(n)
    per = max(1, _MAX_WINDOWS // max(1, len(segs)))
    for a, b in segs:
        n = b - a
        if n <= _WINDOW_FRAMES:
            out.append((a, b))
            continue
        k = min(per, n // _WINDOW_FRAMES)
        for s in np.linspace(a, b - _WINDOW_FRAMES, k).astype(int):
            out.append((int(s), int(s) + _WINDOW_FRAMES))
    return out[: max(_MAX_WINDOWS, len(segs))]


def fit_priors(ica: MotionICA, seed: int = 0) -> tuple[ComponentPrior, ...]:
    """Fit the stationary part of each component's prior to its training curve.

    Windows of the training motions are laid on one time axis with gaps of 10^3 s
    between them, so that the fitted kernel couples no two windows.
    """
    fps = ica.fps or 30.0
    y = ica.transform(ica.train_signals)
    wins = _windows(ica.train_lengths)
    t = np.concatenate([np.arange(b - a) / fps + 1e3 * k for k, (a, b) in enumerate(wins)])
    idx = np.concatenate([np.arange(a, b) for a, b in wins])
    priors = []
    for i in range(ica.n_components):
        kernel = ConstantKernel(1.0, (1e-3, 1e2)) * Matern(
            length_scale=0.3, length_scale_bounds=(1.0 / fps, 10.0), nu=2.5
        ) + WhiteKernel(1e-3, (1e-9, 1.0))
        gp = GaussianProcessRegressor(kernel, normalize_y=False, random_state=seed)
        curve = y[idx, i]
        with warnings.catch_warnings():
            # a hyperparameter at its bound is an answer here (no time structure, or
            # a component smoother than 10 s), not a failure
            warnings.simplefilter("ignore", ConvergenceWarning)
            gp.fit(t[:, None], curve - curve.mean())
        k = gp.kernel_
        priors.append(
            ComponentPrior(
                amplitude=float(k.k1.k1.constant_value),
                length_s=float(k.k1.k2.length_scale),
                noise=float(k.k2.noise_level),
            )
        )
    return tuple(priors)


def _matern52(a: np.ndarray, b: np.ndarray, length: float) -> np.ndarray:
    r = np.sqrt(5.0) * np.abs(a[:, None] - b[None, :]) / length
    return (1.0 + r + r**2 / 3.0) * np.exp(-r)


def _wiener(a: np.ndarray, b: np.ndarray, t0: float) -> np.ndarray:
    return np.minimum(np.maximum(a[:, None] - t0, 0.0), np.maximum(b[None, :] - t0, 0.0))


def condition(
    t_key: np.ndarray,
    y_key: np.ndarray,
    t_out: np.ndarray,
    prior: ComponentPrior,
    beta: float,
) -> np.ndarray:
    """The posterior mean of one component at ``t_out`` given its keyframe values.

    Args:
        t_key: (K,) keyframe times (s), increasing.
        y_key: (K,) or (K, r) keyframe values.
        t_out: (T,) output times (s), within the keyframes' span.
        prior: the stationary part.
        beta: Wiener rate (component units^2 per s); ``inf``: straight lines.

    Returns:
        (T,) or (T, r) the most probable curve through the keyframes.
    """
    y_key = np.asarray(y_key, dtype=np.float64)
    if np.isinf(beta) or len(t_key) < 2:
        if len(t_key) < 2:
            return np.broadcast_to(y_key[0], (len(t_out), *y_key.shape[1:])).copy()
        if y_key.ndim == 1:
            return np.interp(t_out, t_key, y_key)
        return np.column_stack([np.interp(t_out, t_key, c) for c in y_key.T])
    # an unknown constant level; its share scales with beta so that the Wiener part with
    # a diffuse start dominates every direction as beta grows (the straight-line limit)
    level = prior.amplitude + float(np.var(y_key)) + beta * float(t_key[-1] - t_key[0])
    t0 = float(t_key[0])

    def k(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return prior.amplitude * _matern52(a, b, prior.length_s) + beta * _wiener(a, b, t0) + level

    kk = k(t_key, t_key)
    # jitter relative to each diagonal entry: the Wiener part's variance grows from 0
    # at the first keyframe, so one absolute jitter would blur the first keyframes
    kk[np.diag_indices_from(kk)] *= 1.0 + _JITTER
    mean = y_key.mean(axis=0)
    alpha = np.linalg.solve(kk, y_key - mean)
    return k(t_out, t_key) @ alpha + mean


def choose_beta(curves: list[np.ndarray], fps: float, gap: int, prior: ComponentPrior) -> float:
    """The Wiener rate whose in-between at keyframes every ``gap`` frames fits best.

    Args:
        curves: training curves of the component, one (T_k,) array per motion.
        fps: their frame rate (1/s).
        gap: keyframe spacing (frames at ``fps``).
        prior: the stationary part.

    Returns:
        beta (component units^2 per s), ``inf`` for straight lines.
    """
    gap = max(1, int(gap))
    scale = prior.amplitude / (gap / fps)
    errs = np.zeros(len(_BETA_GRID))
    used = False
    for c in curves:
        n = len(c)
        for phase in (0, gap // 2):
            keys = np.arange(phase, n, gap)
            if len(keys) < 3:
                continue
            t = np.arange(keys[0], keys[-1] + 1) / fps
            held = ~np.isin(np.arange(keys[0], keys[-1] + 1), keys)
            truth = c[keys[0] : keys[-1] + 1]
            for j, b in enumerate(_BETA_GRID):
                est = condition(keys / fps, c[keys], t, prior, b * scale)
                errs[j] += float(((est - truth)[held] ** 2).sum())
            used = True
    if not used:
        return np.inf
    # on a tie (a curve the keyframes fix completely) the most line-like rate
    ok = np.flatnonzero(errs <= errs.min())
    return float(_BETA_GRID[int(ok.max())] * scale)
