"""Eq. 13 against a direct computation."""

from __future__ import annotations

import numpy as np

import estimation.refine.terms.torque as torque
from bodymodel.body import get_body
from bodymodel.dynamics.inverse import inverse_dynamics
from estimation.synthetic.synth import synthetic_walk


def test_tau_k_is_the_sum_of_squared_joint_torques() -> None:
    body = get_body()
    m = synthetic_walk(12)
    tau = inverse_dynamics(body, m).tau
    knee_l = 8  # LINK_NAMES index of shank_l, moved by knee_l
    direct = float((tau[:, 6 + 21 : 6 + 24] ** 2).sum())
    assert np.isclose(torque.tau_k(body, np.asarray(m.qpos), m.fps, knee_l), direct, rtol=1e-9)
    root = float((tau[:, :6] ** 2).sum())
    assert np.isclose(torque.tau_k(body, np.asarray(m.qpos), m.fps, 0), root, rtol=1e-9)
    assert torque.tau_k(body, np.asarray(m.qpos), m.fps, 0, fixed_base=True) == 0.0
