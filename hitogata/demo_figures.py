"""Figures the demo draws beside the files the verbs wrote."""

from __future__ import annotations

from pathlib import Path

from bodymodel.dynamics.inverse import inverse_dynamics, link_torque_norms
from bodymodel.formats.motion_files import load_motion
from bodymodel.skeleton import JOINT_NAMES
from hitogata.plots import plot_time_series


def torque_figure(motion_path: Path, png_path: Path) -> None:
    """Joint torque norms over time (N m), one line per 3-DOF joint, floating base."""
    torques = inverse_dynamics(None, load_motion(motion_path))
    norms = link_torque_norms(torques)[:, 1:]  # the pelvis column is the root wrench
    plot_time_series(png_path, torques.times, {"joint torques, floating base": norms},
                     labels=list(JOINT_NAMES), ylabel="|tau| (N m)", columns=1,
                     title="Joint torques (mj_inverse)")  # fmt: skip


def video_still(video: Path, png_path: Path, frame: int) -> None:
    """One frame of a video as a PNG (the README's pictures of overlays)."""
    import imageio.v3 as iio

    from bodymodel.fileio import atomic_path

    rgb = iio.imread(video, index=frame)
    with atomic_path(png_path) as tmp:
        iio.imwrite(tmp, rgb, extension=".png")
