"""A synthetic walk-like motion for the ICA tests (no importer needed)."""

from __future__ import annotations

import numpy as np

from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES, HINGES, NQ


def synthetic_walk(
    n_frames: int = 240,
    fps: float = 30.0,
    seed: int = 0,
    cadence_hz: float = 0.9,
    style: float = 0.0,
) -> Motion:
    """A walk-like motion: every hinge a mix of a few gait harmonics plus noise.

    ``style`` shifts a few joints' means (a person's posture) to make motions differ.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(n_frames) / fps
    ph = 2 * np.pi * cadence_hz * t
    basis = np.column_stack(
        [
            np.sin(ph),
            np.cos(ph),
            np.sin(2 * ph),
            np.cos(2 * ph),
            np.sign(np.sin(ph + 0.3)) * 0.5,
            np.sin(0.31 * ph),
        ]
    )
    mix = rng.normal(scale=0.15, size=(basis.shape[1], len(HINGE_NAMES)))
    hinges = basis @ mix + 0.004 * rng.normal(size=(n_frames, len(HINGE_NAMES)))
    hinges[:, HINGE_NAMES.index("knee_l_y")] += 0.5
    hinges[:, HINGE_NAMES.index("torso_y")] += style
    hinges[:, HINGE_NAMES.index("shoulder_l_x")] += 2 * style
    q = np.zeros((n_frames, NQ))
    q[:, 0] = 1.2 * t
    q[:, 2] = 0.93 + 0.02 * np.cos(2 * ph)
    yaw = 0.1 * np.sin(0.2 * ph)
    pitch = 0.05 * np.sin(2 * ph)
    q[:, 3] = np.cos(yaw / 2) * np.cos(pitch / 2)
    q[:, 4] = -np.sin(yaw / 2) * np.sin(pitch / 2)
    q[:, 5] = np.cos(yaw / 2) * np.sin(pitch / 2)
    q[:, 6] = np.sin(yaw / 2) * np.cos(pitch / 2)
    q[:, HINGES] = hinges
    return Motion.from_qpos(q, fps)
