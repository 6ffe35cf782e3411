"""The patent's Fig. 3: joint-angle curves above, independent-component curves below."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bodymodel.motion import Motion
from ica.model import MotionICA

if TYPE_CHECKING:
    from matplotlib.axes import Axes


def fig3(
    ica: MotionICA,
    motion: Motion | None,
    out: str | os.PathLike,
    n_joints: int = 8,
) -> Path:
    """Draw Fig. 3 to an image file (written atomically).

    Left: the ``n_joints`` hinges that vary most (deg) over time, above the m component
    curves y_i(t) (unit variance), each labelled with its share of the variance. Right:
    the PCA's cumulative variance with the chosen count, and the share per component.

    Args:
        ica: the components.
        motion: the motion to show; None: the motions the ICA was fitted on.
        out: .png, .pdf or .svg.
        n_joints: how many hinges to draw.

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bodymodel.fileio import atomic_path

    if motion is not None:
        theta = ica.signals_of(motion)
        fps = motion.fps
    else:
        theta = np.asarray(ica.train_signals)
        fps = ica.fps or 30.0
    fig = plt.figure(figsize=(11, 7), layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=(3.2, 1))
    ax_j = fig.add_subplot(gs[0, 0])
    ax_c = fig.add_subplot(gs[1, 0], sharex=ax_j)
    ax_p = fig.add_subplot(gs[0, 1])
    ax_v = fig.add_subplot(gs[1, 1])
    _draw_curves(ax_j, ax_c, ica, theta, fps, n_joints)
    _draw_variance(ax_p, ax_v, ica)
    fig.suptitle("Motion and its independent components (JP 2003-150977 A, Fig. 3)")
    path = Path(out)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format=path.suffix.lstrip(".").lower() or "png")
    plt.close(fig)
    return path


def _draw_curves(
    ax_j: Axes, ax_c: Axes, ica: MotionICA, theta: np.ndarray, fps: float, n_joints: int
) -> None:
    """The ``n_joints`` hinges of (T, n) signals ``theta`` that vary most (deg) on
    ``ax_j``, the component curves y_i(t) with their variance shares on ``ax_c``."""
    y = ica.transform(theta)
    t = np.arange(len(theta)) / fps
    names = ica.signal_names
    hinge_cols = [i for i, n in enumerate(names) if n != "root_z"]
    var = theta[:, hinge_cols].var(axis=0)
    show = [hinge_cols[i] for i in np.argsort(-var)[:n_joints]]
    for c in show:
        ax_j.plot(t, np.degrees(theta[:, c]), lw=1.2, label=names[c])
    ax_j.set_ylabel("joint angle (deg)")
    ax_j.set_title(f"joint angles: the {len(show)} that vary most")
    ax_j.legend(fontsize=7, ncol=2, loc="upper right")
    for i in range(ica.n_components):
        ax_c.plot(t, y[:, i], lw=1.2, label=f"IC {i + 1} ({100 * ica.variance_explained[i]:.1f}%)")
    ax_c.set_xlabel("time (s)")
    ax_c.set_ylabel("component (unit variance)")
    ax_c.set_title(f"independent components (fun {ica.fun}, seed {ica.seed})")
    ax_c.legend(fontsize=7, ncol=2, loc="upper right")


def _draw_variance(ax_p: Axes, ax_v: Axes, ica: MotionICA) -> None:
    """The PCA's cumulative variance with the chosen count m on ``ax_p``, the share of
    each component on ``ax_v`` (%)."""
    cum = np.cumsum(ica.pca_variance)
    k = np.arange(1, len(cum) + 1)
    ax_p.plot(k, 100 * cum, "o-", ms=3)
    ax_p.axvline(ica.n_components, color="k", ls="--", lw=0.8)
    ax_p.axhline(100 * cum[ica.n_components - 1], color="k", ls=":", lw=0.8)
    ax_p.set_xlabel("principal axes")
    ax_p.set_ylabel("cumulative variance (%)")
    ax_p.set_title(f"m = {ica.n_components}: {100 * cum[ica.n_components - 1]:.1f}%")
    ax_p.set_ylim(0, 102)
    ax_v.bar(np.arange(1, ica.n_components + 1), 100 * ica.variance_explained)
    ax_v.set_xlabel("component")
    ax_v.set_ylabel("variance explained (%)")
    ax_v.set_xticks(np.arange(1, ica.n_components + 1))
