"""Figures the demo draws from files the verbs wrote."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bodymodel.fileio import atomic_path
from bodymodel.skeleton import JOINT_NAMES


def torque_figure(csv_path: Path, png_path: Path) -> None:
    """Joint torque norms over time (N m), one line per 3-DOF joint, from a torque CSV."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = [ln for ln in Path(csv_path).read_text().splitlines() if not ln.startswith("#")]
    header = lines[0].split(",")
    table = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    time_s = table[:, header.index("time_s")]
    fig, ax = plt.subplots(figsize=(9, 4.5), dpi=110)
    for joint in JOINT_NAMES:
        cols = [
            i
            for i, h in enumerate(header)
            if h.startswith(f"{joint}_") and h[len(joint) + 1] in "xyz"
        ]
        ax.plot(time_s, np.linalg.norm(table[:, cols], axis=1), label=joint)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("joint torque |tau| (N m)")
    ax.set_title("Joint torques, floating base (mj_inverse)")
    ax.legend(ncol=5, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    with atomic_path(png_path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
