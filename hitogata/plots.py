"""Plots over time: joint angles of a motion, and a generic grouped time-series figure.

Figures are drawn with matplotlib's Agg backend (no display needed) and saved
atomically; the suffix of the path picks the format (``.png``, ``.pdf``, ``.svg``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bodymodel.errors import InputError
from bodymodel.fileio import atomic_path, check_output_path
from bodymodel.motion import Motion
from bodymodel.skeleton import AXES, JOINT_NAMES

if TYPE_CHECKING:
    from matplotlib.axes import Axes

PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def plot_time_series(
    path: str | os.PathLike,
    times_s: np.ndarray,
    panels: Mapping[str, np.ndarray],
    *,
    labels: Sequence[str] | Mapping[str, Sequence[str]] | None = None,
    ylabel: str = "",
    title: str = "",
    columns: int = 2,
    sharey: bool = False,
    dpi: int = 100,
) -> Path:
    """Save a figure with one panel per group of series over time.

    Reusable for joint angles, torques (N m), component curves and the like.

    Args:
        path: output image (``.png``, ``.pdf`` or ``.svg``).
        times_s: (T,) times (s), the x axis of every panel.
        panels: panel title -> (T,) or (T, k) values; each column is one line.
        labels: legend entries for the k lines, the same for every panel, or per panel.
        ylabel: y-axis label with its unit, e.g. ``"angle (deg)"``.
        title: figure title.
        columns: panels per row.
        sharey: one y range for all panels.
        dpi: resolution of raster output (dots per inch).

    Returns:
        The path written.

    Raises:
        InputError: unknown suffix, unwritable folder, or series whose length is not T.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = check_output_path(path, PLOT_SUFFIXES)
    t = np.asarray(times_s, dtype=np.float64).ravel()
    if not panels:
        raise InputError("nothing to plot: no panels")
    columns = max(1, min(columns, len(panels)))
    rows = math.ceil(len(panels) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(5.0 * columns, 2.2 * rows + 0.6),
                             sharex=True, sharey=sharey, squeeze=False)  # fmt: skip
    try:
        for ax, (name, values) in zip(axes.flat, panels.items()):
            names = labels.get(name) if isinstance(labels, Mapping) else labels
            # shared labels need one legend; per-panel labels one per panel
            legend = names is not None and (isinstance(labels, Mapping) or ax is axes.flat[0])
            _draw_panel(ax, name, t, values, names, ylabel, legend)
        _show_time_axes(axes, len(panels), columns)
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        with atomic_path(p) as tmp:
            fig.savefig(tmp, dpi=dpi, format=p.suffix[1:])
    finally:
        plt.close(fig)
    return p


def _draw_panel(
    ax: Axes,
    name: str,
    t: np.ndarray,
    values: np.ndarray,
    names: Sequence[str] | None,
    ylabel: str,
    legend: bool,
) -> None:
    """One panel: each column of (T,) or (T, k) ``values`` over the (T,) times ``t``.

    Raises:
        InputError: when ``values`` has not T rows.
    """
    v = np.asarray(values, dtype=np.float64)
    v = v[:, None] if v.ndim == 1 else v
    if v.shape[0] != len(t):
        raise InputError(f"panel {name!r} has {v.shape[0]} values, the times {len(t)}")
    for k in range(v.shape[1]):
        ax.plot(t, v[:, k], lw=1.2, label=None if names is None else names[k])
    ax.set_title(name, fontsize=10)
    ax.grid(True, alpha=0.3)
    if ylabel:
        ax.set_ylabel(ylabel)
    if legend:
        ax.legend(fontsize=8, loc="upper right", ncol=min(3, v.shape[1]))


def _show_time_axes(axes: np.ndarray, n_panels: int, columns: int) -> None:
    """Hide the unused panels; the last visible panel of each column carries the time
    axis (the bottom row may be partly hidden)."""
    for ax in axes.flat[n_panels:]:
        ax.set_visible(False)
    for ax in axes.flat[max(0, n_panels - columns) : n_panels]:
        ax.set_xlabel("time (s)")
        ax.xaxis.set_tick_params(labelbottom=True)


def joint_angle_panels(motion: Motion) -> dict[str, np.ndarray]:
    """Joint name -> (T, 3) hinge angles x, y, z of that joint (deg), in model order."""
    deg = np.rad2deg(motion.hinges)
    return {j: deg[:, 3 * i : 3 * i + 3] for i, j in enumerate(JOINT_NAMES)}


def plot_joint_angles(path: str | os.PathLike, motion: Motion, title: str = "") -> Path:
    """Save the joint angles of a motion over time: one panel per joint, 3 hinges each.

    Args:
        path: output image (``.png``, ``.pdf`` or ``.svg``).
        motion: the motion.
        title: figure title (default: frame count and rate).

    Returns:
        The path written.
    """
    labels = [f"{a} ({d})" for a, d in zip(AXES, ("sideways", "flexion", "twist"))]
    return plot_time_series(
        path,
        motion.times,
        joint_angle_panels(motion),
        labels=labels,
        ylabel="angle (deg)",
        title=title or f"joint angles, {motion.n_frames} frames at {motion.fps:g} fps",
    )
