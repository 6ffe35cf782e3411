"""Joint torques of a motion: central differences (eqs 11-12), inverse dynamics by MuJoCo's
``mj_inverse`` or the patent's branch Newton-Euler (eqs 1-9), the per-link sums of eq 13,
torque files (docs/method.md)."""

from bodymodel.dynamics.differences import (
    Derivatives,
    central_differences,
    motion_derivatives,
    root_half_step_velocities,
)
from bodymodel.dynamics.inverse import (
    LINK_DOFS,
    METHODS,
    Torques,
    csv_columns,
    inverse_dynamics,
    inverse_dynamics_states,
    inverse_model,
    link_torque_norms,
    link_torque_sq,
    method_difference,
    save_torques,
    tau_k,
)

__all__ = [
    "LINK_DOFS",
    "METHODS",
    "Derivatives",
    "Torques",
    "central_differences",
    "csv_columns",
    "inverse_dynamics",
    "inverse_dynamics_states",
    "inverse_model",
    "link_torque_norms",
    "link_torque_sq",
    "method_difference",
    "motion_derivatives",
    "root_half_step_velocities",
    "save_torques",
    "tau_k",
]
