"""Which series of a motion the ICA sees, and how they go back into a motion.

By default the signals are the 30 hinge angles (rad) in ``HINGE_NAMES`` order. Two
optional groups add the root:

- ``root_z``: the pelvis height (m). Metres and radians mix in one covariance; a walk's
  bounce of a few cm then weighs like an angle of a few hundredths of a rad, which is
  about right for its visual importance, so no rescaling is applied.
- ``root_pitch``, ``root_roll``: the pelvis orientation without its heading, as the
  pitch and roll (rad) of the intrinsic z-y'-x'' Euler angles (the ones the motion CSV
  uses). The heading (yaw) and the horizontal position are where the person goes, not
  how they move, so they stay out of the signals and are kept from the motion being
  edited (or interpolated between keyframes) when signals are turned back into poses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel.errors import InputError
from bodymodel.rotations import yaw_pitch_roll
from bodymodel.skeleton import HINGE_NAMES, HINGES, NQ, ROOT_QUAT

ROOT_HEIGHT_NAMES: tuple[str, ...] = ("root_z",)
ROOT_TILT_NAMES: tuple[str, ...] = ("root_pitch", "root_roll")


@dataclass(frozen=True)
class SignalSpec:
    """The choice of signals.

    Attributes:
        root_height: add the pelvis height ``root_z`` (m).
        root_orientation: add the pelvis pitch and roll (rad), heading excluded.
    """

    root_height: bool = False
    root_orientation: bool = False

    @property
    def names(self) -> tuple[str, ...]:
        """Signal names, in column order: hinges, then ``root_z``, then pitch and roll."""
        names = HINGE_NAMES
        if self.root_height:
            names = names + ROOT_HEIGHT_NAMES
        if self.root_orientation:
            names = names + ROOT_TILT_NAMES
        return names

    @property
    def size(self) -> int:
        return len(self.names)

    @property
    def has_root(self) -> bool:
        return self.root_height or self.root_orientation

    @classmethod
    def from_names(cls, names: tuple[str, ...] | list[str]) -> SignalSpec:
        """The spec whose :attr:`names` are ``names``.

        Raises:
            InputError: when ``names`` is no spec's list (a file from elsewhere).
        """
        names = tuple(str(n) for n in names)
        for spec in (cls(), cls(True, False), cls(False, True), cls(True, True)):
            if spec.names == names:
                return spec
        raise InputError(f"unknown signal names {names[:3]}...: not hitogata's hinge signals")


def qpos_to_signals(qpos: np.ndarray, spec: SignalSpec) -> np.ndarray:
    """The signals of poses.

    Args:
        qpos: (T, 37) poses (root position m, quaternion w x y z, 30 hinges rad).
        spec: which signals.

    Returns:
        (T, spec.size) signals in ``spec.names`` order (rad; ``root_z`` in m).
    """
    q = np.asarray(qpos, dtype=np.float64)
    cols = [q[:, HINGES]]
    if spec.root_height:
        cols.append(q[:, 2:3])
    if spec.root_orientation:
        ypr = yaw_pitch_roll(q[:, ROOT_QUAT])
        # the Euler angles jump by 2 pi where a tilt crosses +-pi; unwrapping keeps the
        # series continuous for PCA (pitch stays in (-pi/2, pi/2) by construction)
        cols.append(np.column_stack([ypr[:, 1], np.unwrap(ypr[:, 2])]))
    return np.hstack(cols)


def signals_to_qpos(signals: np.ndarray, base_qpos: np.ndarray, spec: SignalSpec) -> np.ndarray:
    """Poses with the signals put back into ``base_qpos``.

    What the signals do not hold comes from ``base_qpos``: the horizontal root position,
    the heading (yaw), and the root height and tilt when they are not signals.

    Args:
        signals: (T, spec.size) signals in ``spec.names`` order.
        base_qpos: (T, 37) poses that give the rest.
        spec: which signals.

    Returns:
        (T, 37) poses.
    """
    s = np.asarray(signals, dtype=np.float64)
    q = np.array(base_qpos, dtype=np.float64, copy=True)
    if s.ndim != 2 or s.shape[1] != spec.size or q.shape != (len(s), NQ):
        raise InputError(
            f"signals {s.shape} and base poses {q.shape} do not match {spec.size} signals"
        )
    n_h = len(HINGE_NAMES)
    q[:, HINGES] = s[:, :n_h]
    col = n_h
    if spec.root_height:
        q[:, 2] = s[:, col]
        col += 1
    if spec.root_orientation:
        ypr = yaw_pitch_roll(q[:, ROOT_QUAT])
        ypr[:, 1] = s[:, col]
        ypr[:, 2] = s[:, col + 1]
        q[:, ROOT_QUAT] = Rotation.from_euler("ZYX", ypr).as_quat(scalar_first=True)
    return q
