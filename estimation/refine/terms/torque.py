"""The torque term (eq. 13): the squared joint torques of the link's joint over the frames.

The motion's velocities and accelerations come from central differences (eqs 11-12,
:mod:`bodymodel.dynamics.differences`) and its generalised forces from the branch
Newton-Euler (eqs 1-9, :mod:`bodymodel.dynamics.newton_euler`), floating base by default
(the pelvis' "torque" is then the residual wrench, what the recorded motion needs from
outside the body) or the patent's fixed base (the pelvis then has no torque term). Frame
f's torque depends on frames f-1..f+1. The term is scaled so that it is ``alpha`` at the
start of the solve (N^2 m^2 against squared luminance: the shares matter, not the units).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from bodymodel.body import Body
from bodymodel.dynamics.differences import central_differences
from bodymodel.dynamics.inverse import LINK_DOFS, inverse_dynamics_states


def joint_torques(body: Body, qpos: np.ndarray, fps: float, fixed_base: bool = False) -> np.ndarray:
    """(F-2, 36) generalised forces at frames 1 .. F-2 of poses (F, 37) (eqs 9, 11-12)."""
    d = central_differences(qpos, fps)
    return inverse_dynamics_states(body, d.qpos, d.qvel, d.qacc, fixed_base, method="newton-euler")


def link_torque(tau: np.ndarray, link: int) -> np.ndarray:
    """(F-2, n) the components of link ``link``'s joint (6 for the pelvis, 3 otherwise)."""
    return tau[:, LINK_DOFS[link]]


def tau_k(body: Body, qpos: np.ndarray, fps: float, link: int, fixed_base: bool = False) -> float:
    """Eq. 13: sum over frames 1 .. F-2 of the squared torque norm of a link's joint."""
    if fixed_base and link == 0:
        return 0.0
    return float((link_torque(joint_torques(body, qpos, fps, fixed_base), link) ** 2).sum())


class TorqueTerm:
    """Eq. 13 for one link's solve: one row per frame 1 .. F-2 and joint component.

    Args:
        body: the body.
        fps: frame rate (frames/s).
        fixed_base: the patent's fixed base.
        link: the link solved (index into ``LINK_NAMES``).
        qpos_of: (F, 37) poses of the motion at (F, nch) channel values of the link.
        values0: (F, nch) the channel values at the start (the term is ``alpha`` there).
        alpha: ``EstimateSettings.alpha``.
    """

    name = "torque"

    def __init__(self, body: Body, fps: float, fixed_base: bool, link: int,
                 qpos_of: Callable[[np.ndarray], np.ndarray], values0: np.ndarray,
                 alpha: float) -> None:  # fmt: skip
        self.body, self.fps, self.fixed_base, self.link, self.qpos_of = (body, fps, fixed_base,
                                                                         link, qpos_of)  # fmt: skip
        self.scale = 1.0
        tau0 = self.torques(values0).ravel()
        self.scale = float(np.sqrt(alpha / max(float(tau0 @ tau0), 1e-12)))

    def torques(self, values: np.ndarray) -> np.ndarray:
        """(F-2, nch) the joint's torques (N m; N for the root force) at channel values."""
        tau = joint_torques(self.body, self.qpos_of(values), self.fps, self.fixed_base)
        return np.hstack([link_torque(tau, self.link)])

    def residuals(self, values: np.ndarray) -> np.ndarray:
        """The term's rows at (F, nch) channel values, scaled."""
        return self.scale * self.torques(values).ravel()

    def value(self, values: np.ndarray) -> float:
        r = self.residuals(values)
        return float(r @ r)

    def frame_costs(self, values: np.ndarray) -> np.ndarray:
        """(F-2,) the term's squared rows summed per frame 1 .. F-2."""
        tau = self.scale * self.torques(values)
        return (tau * tau).sum(1)

    def jacobian(self, values: np.ndarray, moving: np.ndarray, nz_rows: np.ndarray,
                 nz_w: np.ndarray, h: float = 1e-4
                 ) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray], int]:  # fmt: skip
        """The term's Jacobian over the control values by finite differences.

        Frame f's torque depends on frames f-1..f+1, so three probes per moving channel
        (shifting the frames of one class mod 3 at once) give every column.

        Args:
            values: (F, nch) the channel values.
            moving: (nmv,) the channels the solve moves (indices into the values' columns).
            nz_rows: (F, 4) each frame's control rows with nonzero weight (Bezier locality).
            nz_w: (F, 4) their weights.
            h: the finite-difference step.

        Returns:
            ``(rows, cols, vals, n_rows)``: the nonzero entries (lists of arrays, rows from
            0) and the term's row count; control value ``(row r, moving channel c)`` is
            column ``r * nmv + c``.
        """
        n_frames = len(values)
        nch = len(moving)
        tau0 = self.torques(values)
        g = np.arange(n_frames - 2)
        nj = tau0.shape[1]
        rows, cols, vals = [], [], []
        for c, ch in enumerate(moving):
            for k in range(3):
                vp = values.copy()
                vp[np.arange(n_frames) % 3 == k, ch] += h
                dtau = self.scale * (self.torques(vp) - tau0) / h
                fk = g + ((k - g) % 3)  # the frame of class k among g, g+1, g+2
                w, ctrl = nz_w[fk], nz_rows[fk]
                for j in range(nj):
                    e = dtau[:, j][:, None] * w
                    keep = e != 0
                    rows.append(np.broadcast_to((g * nj + j)[:, None], e.shape)[keep])
                    cols.append((ctrl * nch + c)[keep])
                    vals.append(e[keep])
        return rows, cols, vals, len(g) * nj
