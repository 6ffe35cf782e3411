"""The ``MotionICA``: centring, PCA whitening, FastICA, and the way back (【0015】-【0019】).

With theta(t) the (n,) signals of frame t (``ica.signals``), C their mean, E and D the
eigenvectors and eigenvalues of their covariance (1/T normalisation) and m the component
count:

- whitening: x = V (theta - C), V = D^-1/2 E^T (m, n), so that cov(x) = I;
- FastICA in the whitened space: y = W x with W (m, m) orthogonal;
- unmixing B = W V (m, n), basis A = E D^1/2 W^T (n, m): column a_i = E D^1/2 w_i;
- reconstruction theta(t) = A y(t) + C (+ the residual, the part of theta - C outside
  the span of E, which the m components cannot hold).

B A = I, the components are uncorrelated with unit variance, and the variance of theta
that component i explains is |a_i|^2 / trace(cov theta).

Stable order and signs: components are sorted by variance explained, largest first, and
each a_i is flipped so that its entry of largest magnitude is positive.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from sklearn.decomposition import FastICA
from sklearn.exceptions import ConvergenceWarning

from bodymodel.anthropometry import BodyParams
from bodymodel.arrays import readonly
from bodymodel.errors import InputError
from bodymodel.fileio import load_npz, save_npz
from bodymodel.formats.motion_files import body_arrays, body_from_arrays
from bodymodel.limits import check_fps
from bodymodel.motion import Motion
from ica.signals import SignalSpec, qpos_to_signals, signals_to_qpos

FORMAT = "hitogata-ica"
VERSION = 1
DEFAULT_VARIANCE = 0.90
"""The patent's cumulative contribution for the component count (【0020】)."""
FUNS = {"tanh": "logcosh", "cube": "cube", "exp": "exp"}
"""Contrast functions: our name (the g of the fixed-point update) -> scikit-learn's."""
_RANK_TOL = 1e-12
_STILL_RMS = 1e-9
"""Signals whose total RMS about their mean is below this (relative to their size) are
taken as still: what is left is rounding."""


def component_count(eigenvalues: np.ndarray, variance: float) -> int:
    """The smallest count of leading eigenvalues whose share of the total reaches ``variance``.

    Args:
        eigenvalues: (n,) covariance eigenvalues, largest first.
        variance: the share, in (0, 1].

    Raises:
        InputError: for a share outside (0, 1] or signals that do not vary at all.
    """
    if not (np.isfinite(variance) and 0.0 < variance <= 1.0):
        raise InputError(f"the variance threshold must be in (0, 1], got {variance}")
    ev = np.clip(np.asarray(eigenvalues, dtype=np.float64), 0.0, None)
    total = ev.sum()
    if total <= 0:
        raise InputError("the signals do not vary: nothing to analyse")
    cum = np.cumsum(ev) / total
    # a share of exactly 1 must not be missed by rounding in the cumulative sum
    return int(np.searchsorted(cum, variance - 1e-12) + 1)


@dataclass(frozen=True)
class MotionICA:
    """Independent components of motion signals, and the way back to poses.

    Attributes:
        mean: (n,) C, the signals' mean (rad; ``root_z`` m).
        eigenvalues: (n,) all covariance eigenvalues, largest first (rad^2).
        eigenvectors: (n, m) E, the leading m eigenvectors (columns).
        unmixing_white: (m, m) W, orthogonal; y = W x.
        basis: (n, m) A; column i is a_i = E D^1/2 w_i.
        unmixing: (m, n) B = W V; y = B (theta - C).
        variance_explained: (m,) share of the total variance per component.
        fun: contrast function of the fixed-point update: ``tanh``, ``cube`` or ``exp``.
        seed: random state of FastICA.
        algorithm: ``parallel`` (symmetric) or ``deflation``.
        converged: whether FastICA met its tolerance.
        spec: which signals (:class:`SignalSpec`); ``signal_names`` lists them.
        body: the body of the motions fitted, or None for bare signals.
        fps: frame rate of the motions fitted (1/s), or None for bare signals.
        train_signals: (T, n) the signals fitted, motions stacked (kept for plots and for
            the learned interpolation priors).
        train_lengths: (k,) frames of each motion in ``train_signals``.
        mean_root_height_m: mean pelvis height of the motions fitted (m), or None.
    """

    mean: np.ndarray = field(repr=False)
    eigenvalues: np.ndarray = field(repr=False)
    eigenvectors: np.ndarray = field(repr=False)
    unmixing_white: np.ndarray = field(repr=False)
    basis: np.ndarray = field(repr=False)
    unmixing: np.ndarray = field(repr=False)
    variance_explained: np.ndarray
    fun: str = "tanh"
    seed: int = 0
    algorithm: str = "parallel"
    converged: bool = True
    spec: SignalSpec = field(default_factory=SignalSpec)
    body: BodyParams | None = None
    fps: float | None = None
    train_signals: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    train_lengths: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    mean_root_height_m: float | None = None

    def __post_init__(self) -> None:
        n, m = np.shape(self.basis)
        shapes = {
            "mean": (np.shape(self.mean), (n,)),
            "eigenvalues": (np.shape(self.eigenvalues), (n,)),
            "eigenvectors": (np.shape(self.eigenvectors), (n, m)),
            "unmixing_white": (np.shape(self.unmixing_white), (m, m)),
            "unmixing": (np.shape(self.unmixing), (m, n)),
            "variance_explained": (np.shape(self.variance_explained), (m,)),
        }
        for name, (got, want) in shapes.items():
            if got != want:
                raise InputError(f"ICA {name} has shape {got}, expected {want}")
        if n != self.spec.size:
            raise InputError(f"ICA has {n} signals but its signal spec names {self.spec.size}")
        for name in ("mean", "eigenvalues", "eigenvectors", "unmixing_white", "basis",
                     "unmixing", "variance_explained"):  # fmt: skip
            a = getattr(self, name)
            if not np.isfinite(a).all():
                raise InputError(f"ICA {name} has a non-finite value")
            object.__setattr__(self, name, readonly(a))
        ev = np.asarray(self.eigenvalues, dtype=np.float64)
        if ev.size and (ev < -_RANK_TOL * max(1.0, float(np.nanmax(np.abs(ev))))).any():
            raise InputError("ICA eigenvalues must not be negative (a covariance's are not)")
        if self.fps is not None:
            check_fps(self.fps, "the ICA's fps")
        ts = np.zeros((0, n)) if self.train_signals is None else self.train_signals
        if not np.isfinite(np.asarray(ts, dtype=np.float64)).all():
            raise InputError("ICA train_signals have a non-finite value")
        tl = np.array([len(ts)]) if self.train_lengths is None else self.train_lengths
        tl_f = np.asarray(tl, dtype=np.float64)
        counts = np.isfinite(tl_f).all() and (tl_f == np.round(tl_f)).all()
        if not (counts and (tl_f >= 0).all() and (tl_f <= 2**40).all()):
            raise InputError("ICA train_lengths must be counts of frames")
        object.__setattr__(self, "train_signals", readonly(np.reshape(ts, (-1, n))))
        object.__setattr__(self, "train_lengths", readonly(tl, np.int64))
        if self.fun not in FUNS:
            raise InputError(
                f"unknown contrast function {self.fun!r}; use one of {', '.join(FUNS)}"
            )

    # ---------------------------------------------------------------- sizes and names

    @property
    def n_signals(self) -> int:
        return int(self.basis.shape[0])

    @property
    def n_components(self) -> int:
        return int(self.basis.shape[1])

    @property
    def signal_names(self) -> tuple[str, ...]:
        return self.spec.names

    @property
    def whitening(self) -> np.ndarray:
        """(m, n) V = D^-1/2 E^T."""
        return self.eigenvectors.T / np.sqrt(self.eigenvalues[: self.n_components])[:, None]

    @property
    def pca_variance(self) -> np.ndarray:
        """(n,) share of the total variance of each principal axis."""
        return self.eigenvalues / self.eigenvalues.sum()

    @property
    def total_variance(self) -> float:
        """Trace of the signals' covariance (rad^2)."""
        return float(self.eigenvalues.sum())

    def component_index(self, component: int) -> int:
        """The 0-based column of a 1-based component number.

        Raises:
            InputError: for a number outside 1..m.
        """
        if isinstance(component, bool) or not isinstance(component, int | np.integer):
            raise InputError(f"a component number must be an integer, got {component!r}")
        if not 1 <= component <= self.n_components:
            raise InputError(
                f"component {component} is out of range: this ICA has components 1..{self.n_components}"
            )
        return int(component) - 1

    # ---------------------------------------------------------------- fitting

    @classmethod
    def fit(
        cls,
        motions: Motion | Sequence[Motion],
        *,
        variance: float = DEFAULT_VARIANCE,
        n_components: int | None = None,
        fun: str = "tanh",
        seed: int = 0,
        algorithm: str = "parallel",
        spec: SignalSpec | None = None,
    ) -> MotionICA:
        """Fit on one motion or several of the same body, stacked (one common mean C).

        Args:
            motions: a motion or a sequence of them, all on one body.
            variance: cumulative variance share that sets m (ignored with ``n_components``).
            n_components: m itself, instead of ``variance``.
            fun: ``tanh`` (g = tanh u, G = log cosh u), ``cube`` (g = u^3) or ``exp``.
            seed: random state of FastICA's initial W.
            algorithm: ``parallel`` (symmetric decorrelation) or ``deflation``.
            spec: which signals; hinges only by default.

        Raises:
            InputError: for mixed bodies, or what :meth:`fit_signals` refuses.
        """
        ms = [motions] if isinstance(motions, Motion) else list(motions)
        if not ms:
            raise InputError("no motion to fit")
        body, fps = ms[0].body, ms[0].fps
        for k, mo in enumerate(ms[1:], start=1):
            if mo.body != body:
                raise InputError(
                    f"motion {k + 1} is on another body ({mo.body}) than motion 1 ({body})"
                )
        spec = spec or SignalSpec()
        ica = cls.fit_signals(
            [qpos_to_signals(mo.qpos, spec) for mo in ms],
            variance=variance, n_components=n_components, fun=fun, seed=seed,
            algorithm=algorithm, spec=spec,
        )  # fmt: skip
        if any(mo.fps != fps for mo in ms):
            warnings.warn("motions fitted together have different frame rates", stacklevel=2)
        heights = np.concatenate([mo.root_pos[:, 2] for mo in ms])
        return dataclasses.replace(
            ica, body=body, fps=fps, mean_root_height_m=float(heights.mean())
        )

    @classmethod
    def fit_signals(
        cls,
        signals: np.ndarray | Sequence[np.ndarray],
        *,
        variance: float = DEFAULT_VARIANCE,
        n_components: int | None = None,
        fun: str = "tanh",
        seed: int = 0,
        algorithm: str = "parallel",
        spec: SignalSpec | None = None,
    ) -> MotionICA:
        """Fit on bare signals: an (T, n) array or a sequence of them, stacked.

        ``spec`` names the columns; for columns that are not hinge signals (synthetic
        tests) pass ``spec=None`` and n of any size: the spec is then only a label.

        Raises:
            InputError: for a threshold outside (0, 1], m > n, fewer frames than
                signals, non-finite values, or more components than varying directions.
        """
        theta, lengths = _stacked(signals)
        n = theta.shape[1]
        if fun not in FUNS:
            raise InputError(f"unknown contrast function {fun!r}; use one of {', '.join(FUNS)}")
        if algorithm not in ("parallel", "deflation"):
            raise InputError(f"algorithm must be parallel or deflation, got {algorithm!r}")
        if spec is None:
            spec = SignalSpec() if n == SignalSpec().size else _BareSpec(count=n)

        mean = theta.mean(axis=0)
        centred = theta - mean
        ev, evec = _eigen(centred)
        total = ev.sum()
        if not np.sqrt(total) > _STILL_RMS * max(1.0, float(np.abs(mean).max())):
            raise InputError(
                f"the signals do not vary (RMS {np.sqrt(max(total, 0.0)):.2g}): a motion that "
                "does not move has no components"
            )
        m = _chosen_count(ev, n, variance, n_components)
        e_m, d_m = evec[:, :m], ev[:m]
        x = centred @ e_m / np.sqrt(d_m)  # (T, m), cov(x) = I
        w, converged = _fastica(x, fun, algorithm, seed)
        w, a, share = _ordered(w, (e_m * np.sqrt(d_m)) @ w.T, total)
        b = w @ (e_m.T / np.sqrt(d_m)[:, None])
        return cls(
            mean=mean, eigenvalues=ev, eigenvectors=e_m, unmixing_white=w, basis=a,
            unmixing=b, variance_explained=share, fun=fun, seed=int(seed),
            algorithm=algorithm, converged=converged, spec=spec, train_signals=theta,
            train_lengths=lengths,
        )  # fmt: skip

    # ---------------------------------------------------------------- transforms

    def require_motion_signals(self) -> None:
        """Raise unless this ICA's signals are a motion's (hinges, optionally the root).

        Raises:
            InputError: for an ICA fitted on bare signals, or a file whose signal names
                are no hitogata list.
        """
        if isinstance(self.spec, _BareSpec) or self.spec.size != self.n_signals:
            raise InputError(
                f"this ICA's {self.n_signals} signals are not a motion's hinge signals "
                "(its signal_names are no hitogata list), so it cannot be applied to a motion"
            )

    def signals_of(self, motion: Motion | np.ndarray) -> np.ndarray:
        """(T, n) signals of a motion on this ICA's body, or an (T, n) array as is.

        Raises:
            InputError: for a motion on another body, or an array of the wrong width.
        """
        if isinstance(motion, Motion):
            self.require_motion_signals()
            if self.body is not None and motion.body != self.body:
                raise InputError(
                    f"the motion is on another body ({motion.body}) than the ICA's ({self.body})"
                )
            return qpos_to_signals(motion.qpos, self.spec)
        s = np.asarray(motion, dtype=np.float64)
        if s.ndim == 1:
            s = s[None, :]
        if s.ndim != 2 or s.shape[1] != self.n_signals:
            raise InputError(f"signals must have shape (frames, {self.n_signals}), got {s.shape}")
        if not np.isfinite(s).all():
            raise InputError("the signals have a non-finite value")
        return s

    def transform(self, motion: Motion | np.ndarray) -> np.ndarray:
        """(T, m) component curves y(t) = B (theta(t) - C)."""
        return (self.signals_of(motion) - self.mean) @ self.unmixing.T

    def residual(self, motion: Motion | np.ndarray) -> np.ndarray:
        """(T, n) the part of theta - C outside the components' subspace."""
        centred = self.signals_of(motion) - self.mean
        return centred - centred @ self.unmixing.T @ self.basis.T

    def inverse_transform(self, y: np.ndarray, residual: np.ndarray | None = None) -> np.ndarray:
        """(T, n) signals theta(t) = A y(t) + C (+ residual).

        Args:
            y: (T, m) component curves.
            residual: (T, n) from :meth:`residual`, to give back what the subspace drops.
        """
        y = np.asarray(y, dtype=np.float64)
        if y.ndim != 2 or y.shape[1] != self.n_components:
            raise InputError(
                f"component curves must have shape (frames, {self.n_components}), got {y.shape}"
            )
        theta = y @ self.basis.T + self.mean
        if residual is not None:
            r = np.asarray(residual, dtype=np.float64)
            if r.shape != theta.shape:
                raise InputError(f"residual has shape {r.shape}, expected {theta.shape}")
            theta = theta + r
        return theta

    def to_motion(self, signals: np.ndarray, like: Motion) -> Motion:
        """A motion with these (T, n) signals and the rest (path, heading) of ``like``."""
        q = signals_to_qpos(signals, like.qpos, self.spec)
        return Motion.from_qpos(q, like.fps, like.body)

    def reconstruct(self, motion: Motion, keep_residual: bool = True) -> Motion:
        """The motion mapped to components and back (exact with the residual kept)."""
        y = self.transform(motion)
        r = self.residual(motion) if keep_residual else None
        return self.to_motion(self.inverse_transform(y, r), motion)

    # ---------------------------------------------------------------- files

    def save(self, path: str | os.PathLike) -> None:
        """Write the ICA as ``.npz`` (atomic)."""
        extra: dict[str, object] = {}
        if self.body is not None:
            extra.update(body_arrays(self.body))
        if self.fps is not None:
            extra["fps"] = np.float64(self.fps)
        if self.mean_root_height_m is not None:
            extra["mean_root_height_m"] = np.float64(self.mean_root_height_m)
        save_npz(
            path,
            format=np.str_(FORMAT), version=np.int64(VERSION), mean=self.mean,
            eigenvalues=self.eigenvalues, eigenvectors=self.eigenvectors,
            unmixing_white=self.unmixing_white, basis=self.basis, unmixing=self.unmixing,
            variance_explained=self.variance_explained, fun=np.str_(self.fun),
            seed=np.int64(self.seed), algorithm=np.str_(self.algorithm),
            converged=np.bool_(self.converged), signal_names=np.array(self.signal_names),
            train_signals=self.train_signals, train_lengths=self.train_lengths, **extra,
        )  # fmt: skip

    @classmethod
    def load(cls, path: str | os.PathLike) -> MotionICA:
        """Read an ICA written by :meth:`save`.

        Raises:
            InputError: for a file that is not a hitogata ICA.
        """
        keys = ("format", "mean", "eigenvalues", "eigenvectors", "unmixing_white", "basis",
                "unmixing", "variance_explained", "signal_names")  # fmt: skip
        data = load_npz(path, required=keys)
        if str(data["format"]) != FORMAT:
            raise InputError(f"{path} is a {str(data['format'])!r} file, not an ICA ({FORMAT})")
        if "version" in data:
            v = np.asarray(data["version"]).reshape(-1)
            version = int(v[0]) if v.size == 1 and v.dtype.kind in "iu" else -1
            if not 1 <= version <= VERSION:
                raise InputError(f"{path}: ICA format version {version}; this hitogata reads "
                                 f"1 to {VERSION}")  # fmt: skip
        names = tuple(str(s) for s in data["signal_names"])
        try:
            spec: SignalSpec = SignalSpec.from_names(names)
        except InputError:
            spec = _BareSpec(count=len(names))
        try:
            return cls(
                mean=data["mean"], eigenvalues=data["eigenvalues"],
                eigenvectors=data["eigenvectors"], unmixing_white=data["unmixing_white"],
                basis=data["basis"], unmixing=data["unmixing"],
                variance_explained=data["variance_explained"], fun=str(data.get("fun", "tanh")),
                seed=int(data.get("seed", 0)), algorithm=str(data.get("algorithm", "parallel")),
                converged=bool(data.get("converged", True)), spec=spec,
                body=body_from_arrays(data) if "height_m" in data else None,
                fps=check_fps(float(data["fps"]), "the ICA's fps") if "fps" in data else None,
                train_signals=data.get("train_signals"), train_lengths=data.get("train_lengths"),
                mean_root_height_m=(float(data["mean_root_height_m"])
                                    if "mean_root_height_m" in data else None),
            )  # fmt: skip
        except InputError as exc:
            raise InputError(f"{path}: {exc}") from None
        except (TypeError, ValueError, IndexError, KeyError, OverflowError) as exc:
            raise InputError(f"{path}: not a valid ICA file ({exc})") from None


@dataclass(frozen=True)
class _BareSpec(SignalSpec):
    """A label for signals that are not a motion's (synthetic tests): ``s0, s1, ...``."""

    count: int = 0

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f"s{i}" for i in range(self.count))

    @property
    def has_root(self) -> bool:
        return False


def _stacked(signals: np.ndarray | Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(T, n) the signals of one or several motions stacked, and (k,) each one's frames.

    Raises:
        InputError: for arrays that are not 2-D, of different widths, non-finite, or
            fewer frames than signals.
    """
    parts = (
        [signals] if isinstance(signals, np.ndarray) and np.ndim(signals) == 2 else list(signals)
    )
    arrays = [np.asarray(p, dtype=np.float64) for p in parts]
    if not arrays or any(a.ndim != 2 for a in arrays):
        raise InputError("signals must be (frames, signals) arrays")
    n = arrays[0].shape[1]
    if any(a.shape[1] != n for a in arrays):
        raise InputError("all motions must have the same signals")
    theta = np.vstack(arrays)
    if not np.isfinite(theta).all():
        f, c = np.argwhere(~np.isfinite(theta))[0]
        raise InputError(f"the signals have a non-finite value (frame {f}, signal {c})")
    if len(theta) < n:
        raise InputError(
            f"{len(theta)} frames are fewer than the {n} signals: the covariance cannot be estimated"
        )
    return theta, np.array([len(p) for p in arrays])


def _eigen(centred: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (n,), largest first and clipped at 0, and eigenvectors (n, n, columns)
    of the covariance of (T, n) centred signals."""
    cov = centred.T @ centred / len(centred)
    ev, evec = np.linalg.eigh(cov)
    order = np.argsort(ev)[::-1]
    return np.clip(ev[order], 0.0, None), evec[:, order]


def _chosen_count(ev: np.ndarray, n: int, variance: float, n_components: int | None) -> int:
    """The component count m: ``n_components``, or the cumulative ``variance`` share;
    never more than the directions the signals vary in.

    Raises:
        InputError: for a count that is not an integer >= 1, above n or the rank.
    """
    rank = int((ev > _RANK_TOL * max(ev[0], 1e-300)).sum())
    if n_components is None:
        return min(component_count(ev, variance), rank)
    if isinstance(n_components, bool) or not isinstance(n_components, int | np.integer):
        raise InputError(f"the component count must be an integer, got {n_components!r}")
    m = int(n_components)
    if m < 1:
        raise InputError(f"the component count must be at least 1, got {m}")
    if m > n:
        raise InputError(f"{m} components are more than the {n} signals")
    if m > rank:
        raise InputError(f"{m} components asked, but the signals vary in only {rank} directions")
    return m


def _fastica(x: np.ndarray, fun: str, algorithm: str, seed: int) -> tuple[np.ndarray, bool]:
    """The (m, m) orthogonal unmixing W of (T, m) whitened signals by FastICA, and
    whether it converged."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConvergenceWarning)
        ica = FastICA(
            n_components=None, algorithm=algorithm, whiten=False, fun=FUNS[fun],
            max_iter=5000, tol=1e-5, random_state=seed,
        )  # fmt: skip
        ica.fit(x)
    converged = not any(issubclass(w.category, ConvergenceWarning) for w in caught)
    w = np.asarray(ica.components_, dtype=np.float64)
    # the fixed point leaves W orthogonal only to its tolerance; the polar factor
    # makes it exact, so that B A = I and cov(y) = I hold to rounding
    u, _, vt = np.linalg.svd(w)
    return u @ vt, converged


def _ordered(
    w: np.ndarray, a: np.ndarray, total: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """W (m, m), A (n, m) and each component's variance share (m,), the components
    ordered by share (largest first) and signed so that each basis column's largest
    entry is positive."""
    m = a.shape[1]
    share = (a**2).sum(axis=0) / total
    order = np.argsort(-share, kind="stable")
    w, a, share = w[order], a[:, order], share[order]
    peak = a[np.argmax(np.abs(a), axis=0), np.arange(m)]
    signs = np.where(peak < 0, -1.0, 1.0)
    return w * signs[:, None], a * signs[None, :], share
