"""Inverse dynamics of a motion: joint torques by ``mj_inverse`` or by the patent's branch
Newton-Euler (:mod:`bodymodel.dynamics.newton_euler`), and the per-link sums of eq 13.

Two base modes:

- floating base (default): the pelvis moves as recorded. The root's six components are
  the residual wrench, what external forces (the floor) would have to supply: force in
  world axes (N) and moment about the pelvis origin in pelvis axes (N m).
- fixed base, the patent's (eq 3): each frame's pelvis is held at its recorded pose with
  zero velocity and acceleration, so gravity still acts in the right direction; the
  root's components are then the wrench that holds the pelvis.

``mj_inverse`` gives ``M qacc + qfrc_bias - qfrc_passive - qfrc_constraint``. It runs on a
copy of the body's model with constraints and contacts disabled (joint limits and the
floor must not add forces to a recorded motion); the body has no springs, dampers or
armature, which :func:`_solver` checks once per body, so ``qfrc_passive`` is zero and the
result is the rigid-body torque of eq 9.
"""

from __future__ import annotations

import copy
import io
import os
import weakref
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

import bodymodel.dynamics.newton_euler as newton_euler
from bodymodel.arrays import readonly
from bodymodel.body import Body, get_body
from bodymodel.dynamics.branches import branch_model
from bodymodel.dynamics.differences import central_differences
from bodymodel.errors import InputError
from bodymodel.fileio import check_output_path, save_npz, write_text
from bodymodel.motion import Motion
from bodymodel.skeleton import (
    DOF_NAMES,
    HINGE_DOF,
    HINGE_DOFS,
    JOINT_NAMES,
    NQ,
    NV,
    ROOT_ANGULAR,
    ROOT_LINEAR,
    hinge_slice,
)

METHODS = ("mujoco", "newton-euler")

LINK_DOFS: tuple[slice, ...] = (
    slice(0, HINGE_DOF),
    *(
        slice(HINGE_DOF + hinge_slice(j).start, HINGE_DOF + hinge_slice(j).stop)
        for j in JOINT_NAMES
    ),
)
"""For each link in ``LINK_NAMES`` order, the dofs of the joint that moves it: the root's
six for the pelvis, the three hinges of the link's joint otherwise."""


@dataclass(frozen=True)
class Torques:
    """Generalised forces of a motion, frame by frame.

    Attributes:
        frames: (F,) int, the motion's frame numbers (1 .. T-2, where eqs 11-13 hold).
        tau: (F, 36) read-only: root force (N, world axes), root moment (N m, pelvis
            axes, about the pelvis origin), 30 hinge torques (N m), in ``dof_names``
            order.
        dof_names: the 36 dof names (``bodymodel.skeleton.DOF_NAMES``).
        fixed_base: True for the patent's fixed base, False for the floating base.
        fps: frames per second of the motion.
        method: ``"mujoco"`` or ``"newton-euler"``.
    """

    frames: np.ndarray = field(repr=False)
    tau: np.ndarray = field(repr=False)
    dof_names: tuple[str, ...] = DOF_NAMES
    fixed_base: bool = False
    fps: float = 30.0
    method: str = "mujoco"

    def __post_init__(self) -> None:
        frames = np.asarray(self.frames)
        tau = np.asarray(self.tau, dtype=np.float64)
        if frames.ndim != 1 or tau.shape != (len(frames), len(self.dof_names)):
            raise InputError(
                f"tau must have shape (frames, {len(self.dof_names)}) matching frames "
                f"{frames.shape}, got {tau.shape}"
            )
        if self.method not in METHODS:
            raise InputError(f"unknown method {self.method!r}; use one of {', '.join(METHODS)}")
        object.__setattr__(self, "frames", readonly(frames, np.int64))
        object.__setattr__(self, "tau", readonly(tau))
        object.__setattr__(self, "dof_names", tuple(self.dof_names))
        object.__setattr__(self, "fixed_base", bool(self.fixed_base))
        object.__setattr__(self, "fps", float(self.fps))

    @property
    def n_frames(self) -> int:
        return len(self.frames)

    @property
    def times(self) -> np.ndarray:
        """(F,) time of each frame (s)."""
        return self.frames / self.fps

    @property
    def root_force(self) -> np.ndarray:
        """(F, 3) root force, world axes (N)."""
        return self.tau[:, ROOT_LINEAR]

    @property
    def root_moment(self) -> np.ndarray:
        """(F, 3) root moment about the pelvis origin, pelvis axes (N m)."""
        return self.tau[:, ROOT_ANGULAR]

    @property
    def hinge_torques(self) -> np.ndarray:
        """(F, 30) hinge torques (N m) in ``HINGE_NAMES`` order."""
        return self.tau[:, HINGE_DOFS]


class _Solver:
    """A constraint-free copy of a body's model, one MjData and the branch model."""

    def __init__(self, body: Body) -> None:
        model = copy.copy(body.model)  # MjModel's copy is a deep one (mj_copyModel)
        model.opt.disableflags |= (
            mujoco.mjtDisableBit.mjDSBL_CONSTRAINT | mujoco.mjtDisableBit.mjDSBL_CONTACT
        )
        passive = {
            "stiffness": model.jnt_stiffness,
            "damping": model.dof_damping,
            "armature": model.dof_armature,
            "frictionloss": model.dof_frictionloss,
            "gravcomp": model.body_gravcomp,
        }
        for name, values in passive.items():
            if np.any(values != 0.0):
                raise InputError(
                    f"the body's model has nonzero {name}; torques would not be eq 9's"
                )
        if model.opt.density != 0.0 or model.opt.viscosity != 0.0:
            raise InputError("the body's model has fluid forces; torques would not be eq 9's")
        self.model = model
        self.data = mujoco.MjData(model)
        self.branches = branch_model(model)


_SOLVERS: weakref.WeakKeyDictionary[Body, _Solver] = weakref.WeakKeyDictionary()


def _solver(body: Body) -> _Solver:
    solver = _SOLVERS.get(body)
    if solver is None:
        solver = _SOLVERS[body] = _Solver(body)
    return solver


def inverse_model(body: Body) -> mujoco.MjModel:
    """The constraint- and contact-free model that :func:`inverse_dynamics` uses (cached)."""
    return _solver(body).model


def _check_states(qpos: np.ndarray, qvel: np.ndarray, qacc: np.ndarray) -> tuple[np.ndarray, ...]:
    qpos = np.atleast_2d(np.asarray(qpos, dtype=np.float64))
    qvel = np.atleast_2d(np.asarray(qvel, dtype=np.float64))
    qacc = np.atleast_2d(np.asarray(qacc, dtype=np.float64))
    f = len(qpos)
    if qpos.shape != (f, NQ) or qvel.shape != (f, NV) or qacc.shape != (f, NV):
        raise InputError(
            f"states must be qpos (F, {NQ}), qvel and qacc (F, {NV}); got "
            f"{qpos.shape}, {qvel.shape}, {qacc.shape}"
        )
    return qpos, qvel, qacc


def inverse_dynamics_states(
    body: Body,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qacc: np.ndarray,
    fixed_base: bool = False,
    method: str = "mujoco",
) -> np.ndarray:
    """Generalised forces for arbitrary states (the estimator's inner loop).

    Args:
        body: the compiled body; its constraint-free model copy and MjData are cached.
        qpos: (F, 37) poses.
        qvel: (F, 36) velocities (root linear world m/s, angular pelvis rad/s, rad/s).
        qacc: (F, 36) accelerations (m/s^2, rad/s^2).
        fixed_base: hold the pelvis at each pose (zero root velocity and acceleration).
        method: ``"mujoco"`` (a loop over ``mj_inverse``) or ``"newton-euler"``
            (vectorised over frames).

    Returns:
        (F, 36) root force (N, world), root moment (N m, pelvis axes), hinge torques (N m).

    The ``"mujoco"`` path reuses one MjData per body: call it from one thread at a time
    (use processes to run several). Below a few hundred frames it is the faster of the
    two; the vectorised Newton-Euler wins from about T = 300 on
    (``benchmarks/inverse_dynamics.py``).
    """
    qpos, qvel, qacc = _check_states(qpos, qvel, qacc)
    solver = _solver(body)
    if method == "newton-euler":
        return newton_euler.inverse_dynamics(solver.branches, qpos, qvel, qacc, fixed_base)
    if method != "mujoco":
        raise InputError(f"unknown method {method!r}; use one of {', '.join(METHODS)}")
    model, data = solver.model, solver.data
    out = np.empty((len(qpos), NV))
    if fixed_base:
        data.qvel[:HINGE_DOF] = 0.0
        data.qacc[:HINGE_DOF] = 0.0
        for f in range(len(qpos)):
            data.qpos[:] = qpos[f]
            data.qvel[HINGE_DOFS] = qvel[f, HINGE_DOFS]
            data.qacc[HINGE_DOFS] = qacc[f, HINGE_DOFS]
            mujoco.mj_inverse(model, data)
            out[f] = data.qfrc_inverse
    else:
        for f in range(len(qpos)):
            data.qpos[:] = qpos[f]
            data.qvel[:] = qvel[f]
            data.qacc[:] = qacc[f]
            mujoco.mj_inverse(model, data)
            out[f] = data.qfrc_inverse
    return out


def inverse_dynamics(
    body: Body | None,
    motion: Motion,
    fixed_base: bool = False,
    method: str = "mujoco",
) -> Torques:
    """Joint torques of a motion at every frame where eq 13 is defined (1 .. T-2).

    Velocities and accelerations come from central differences (eqs 11-12,
    :func:`bodymodel.dynamics.differences.central_differences`).

    Args:
        body: the body whose masses are used; ``None`` for the motion's own body.
        motion: at least 3 frames.
        fixed_base: the patent's fixed base instead of the floating one.
        method: ``"mujoco"`` or ``"newton-euler"``.

    Returns:
        The torques with the frame numbers they belong to.

    Raises:
        InputError: for fewer than 3 frames or an unknown method.
    """
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; use one of {', '.join(METHODS)}")
    body = body if body is not None else get_body(motion.body)
    d = central_differences(motion.qpos, motion.fps)
    tau = inverse_dynamics_states(body, d.qpos, d.qvel, d.qacc, fixed_base, method)
    return Torques(d.frames, tau, DOF_NAMES, fixed_base, motion.fps, method)


def method_difference(body: Body | None, motion: Motion, fixed_base: bool = False) -> float:
    """Largest |difference| between ``mj_inverse`` and the Newton-Euler torques (N m, N)."""
    a = inverse_dynamics(body, motion, fixed_base, "mujoco").tau
    b = inverse_dynamics(body, motion, fixed_base, "newton-euler").tau
    return float(np.abs(a - b).max())


def _tau_array(torques: Torques | np.ndarray) -> np.ndarray:
    tau = torques.tau if isinstance(torques, Torques) else np.asarray(torques, dtype=np.float64)
    if tau.ndim != 2 or tau.shape[1] != NV:
        raise InputError(f"torques must have shape (frames, {NV}), got {tau.shape}")
    return tau


def link_torque_sq(torques: Torques | np.ndarray) -> np.ndarray:
    """(F, 11) squared norm of each link's joint torque per frame, links in ``LINK_NAMES``
    order: the 3 hinges of the link's joint (N^2 m^2); for the pelvis the root's 6
    components (force N and moment N m together, as the patent's vector torque)."""
    tau = _tau_array(torques)
    sq = tau**2
    return np.stack([sq[:, s].sum(axis=1) for s in LINK_DOFS], axis=1)


def link_torque_norms(torques: Torques | np.ndarray) -> np.ndarray:
    """(F, 11) Euclidean norm of each link's joint torque per frame (N m; see
    :func:`link_torque_sq`)."""
    return np.sqrt(link_torque_sq(torques))


def tau_k(torques: Torques | np.ndarray) -> np.ndarray:
    """(11,) eq 13 per link: the sum over frames of the squared norm of its joint torque
    (N^2 m^2), links in ``LINK_NAMES`` order."""
    return link_torque_sq(torques).sum(axis=0)


def csv_columns(dof_names: tuple[str, ...] = DOF_NAMES) -> tuple[str, ...]:
    """Header of a torque CSV: ``frame``, ``time_s``, then ``<dof>_N`` for the root's
    linear components and ``<dof>_Nm`` for the rest."""
    units = ["_N" if name in ("root_vx", "root_vy", "root_vz") else "_Nm" for name in dof_names]
    return ("frame", "time_s", *(n + u for n, u in zip(dof_names, units, strict=True)))


def save_torques(path: str | os.PathLike, torques: Torques) -> Path:
    """Write torques as ``.npz`` (full precision) or ``.csv`` (a header, 17 digits).

    NPZ keys: ``tau`` (F, 36) float64, ``frames`` (F,), ``times`` (F,) s, ``dof_names``,
    ``fixed_base``, ``fps``, ``method``.

    Raises:
        InputError: for another extension or an unwritable folder.
    """
    p = check_output_path(path, (".csv", ".npz"))
    if p.suffix.lower() == ".npz":
        save_npz(
            p,
            tau=torques.tau,
            frames=torques.frames,
            times=torques.times,
            dof_names=np.array(torques.dof_names),
            fixed_base=np.bool_(torques.fixed_base),
            fps=np.float64(torques.fps),
            method=np.str_(torques.method),
        )
    else:
        table = np.column_stack([torques.frames, torques.times, torques.tau])
        buf = io.StringIO()
        buf.write(",".join(csv_columns(torques.dof_names)) + "\n")
        np.savetxt(buf, table, delimiter=",", fmt=["%d"] + ["%.17g"] * (table.shape[1] - 1))
        write_text(p, buf.getvalue())
    return p
