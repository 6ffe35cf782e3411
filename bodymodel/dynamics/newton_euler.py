"""The patent's branch Newton-Euler inverse dynamics, written by hand (【0009】-【0010】, eqs 1-9).

The body is a tree robot with the pelvis as its base link (【0008】). Following 【0009】
it is cut into s serial chains, the *branches*: a branch runs from a link along the first
child of every link, and each further child starts a new branch. For our skeleton:

    branch 1: pelvis (base, link 0) - torso - head
    branch 2, 3: left, right leg (thigh - shank), hanging from link 0 of branch 1
    branch 4, 5: left, right arm (upper arm - forearm), hanging from the torso

``cob`` is the number of the parent branch and ``col`` the link of it that a branch
hangs from. Each link of a branch is one revolute joint (one hinge). A 3-DOF joint of
the body (three hinges about the x, y, z axes of one MuJoCo body, applied in that order)
becomes three links: the first two are massless, the third carries the segment's mass,
centre of mass and inertia. Massless links at one origin change nothing physically;
they are how a serial-chain method handles a joint with three rotations.

Notation (all per frame, every vector in the frame of the link it belongs to):

- ``R_i``: rotation from link i-1's frame to link i's (columns: link i's axes in i-1),
  ``R_i = R0_i Rot(z_i, q_i)`` with ``R0_i`` the body's fixed orientation in its parent
  (``body_quat``) for the first hinge of a body, the identity otherwise.
- ``p_i``: origin of link i in link i-1's frame (``body_pos`` for the first hinge of a
  body, zero for the two that follow it).
- ``z_i``: the hinge axis in link i's frame, the ``z0`` of eq 7 (MuJoCo's ``jnt_axis``;
  the patent's Denavit-Hartenberg frames put it on z, ours are the segment's own axes).
- ``m_i, c_i, I_i``: mass, centre of mass and inertia about it, read from the MjModel
  (``body_mass``, ``body_ipos``, ``body_inertia`` rotated by ``body_iquat``), so that
  this and ``mj_inverse`` use the same numbers.
- ``B^k = (B_R, B_p)``: the fixed transform from link ``col`` of branch ``cob`` to the
  base frame (link 0) of branch k: the child body's ``body_quat`` and ``body_pos``; its
  first hinge then has ``p = 0`` and ``R0 = I``.

Forward pass (velocities and accelerations, branch 1 first, then every other branch
from the state of its parent link carried through ``B^k``, eqs 4-6):

    w_i   = R_i^T w_{i-1} + q'_i z_i
    dw_i  = R_i^T dw_{i-1} + (R_i^T w_{i-1}) x q'_i z_i + q''_i z_i
    dv_i  = R_i^T (dv_{i-1} + dw_{i-1} x p_i + w_{i-1} x (w_{i-1} x p_i))
    dvc_i = dv_i + dw_i x c_i + w_i x (w_i x c_i)
    F_i   = m_i dvc_i                                  (eq 1)
    N_i   = I_i dw_i + w_i x I_i w_i                   (eq 2)

Eq 2 as printed, N = I dw, omits the gyroscopic term ``w x I w``, which is zero only
for a body that does not rotate; we keep it (MuJoCo's model has it too).

Base (eq 3): with a fixed base, link 0 of branch 1 has w = 0, dw = 0 and the linear
acceleration dv_0 = -g (gravity entered as an upward acceleration of the base, so that
every link feels it), in pelvis axes: ``R_pelvis^T (-g)``. With a floating base it
starts from the root's recorded state: w_0 and dw_0 are the free joint's angular
velocity and acceleration (pelvis axes), dv_0 = R_pelvis^T (a_root - g).

Backward pass (forces and moments on each link from its parent, branches s .. 1, links
n_k .. 1; a branch's link 0 hands its force to link ``col`` of branch ``cob``):

    f_i = F_i + R_{i+1} f_{i+1} + sum_children B_R f_0
    n_i = N_i + c_i x F_i + R_{i+1} n_{i+1} + p_{i+1} x R_{i+1} f_{i+1}
              + sum_children (B_R n_0 + B_p x B_R f_0)
    tau_i = z_i . n_i                                  (eq 7, revolute)

All joints here are revolute: eq 8 (``z0 . f`` for a prismatic joint) has no use. The
root's six components are the force and moment the pelvis needs from outside: force
``R_pelvis f_0`` in world axes (N) and moment ``n_0`` about the pelvis origin in pelvis
axes (N m), the order and frames of MuJoCo's free-joint dofs. Together they are
tau = M(q) q'' + h(q, q') + g(q) of eq 9.

Every quantity is an array over frames ((T, 3) vectors; a hinge's R_i is applied from
per-frame cos q_i and sin q_i, see :class:`HingeTurn`); the Python loops run over the
31 links only. Checked against ``mj_inverse`` to 1e-9 N m (tests/bodymodel/
test_newton_euler.py; the differences seen are about 1e-11 on states with torques of
thousands of N m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bodymodel.dynamics.branches import Branch, BranchModel, NELink
from bodymodel.errors import InputError
from bodymodel.rotations import quat_to_matrix, skew
from bodymodel.skeleton import ROOT_ANGULAR, ROOT_LINEAR, ROOT_QUAT

# Long motions run in blocks of frames: a block's few hundred (T, 3) temporaries then stay
# in the CPU cache (measured: about a quarter faster per frame at T = 10,000)
_CHUNK_FRAMES = 2048


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of two (T, 3) arrays."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class HingeTurn:
    """R_i = R0_i Rot(z_i, q_i) over frames, applied to (T, 3) vectors.

    About a coordinate axis (every hinge of our body) Rot changes two components of a
    vector, which costs a third of a general (T, 3, 3) product; other axes fall back to
    Rodrigues' matrix.
    """

    def __init__(self, link: NELink, cos_q: np.ndarray, sin_q: np.ndarray) -> None:
        self.c, self.s = cos_q, sin_q
        self.axis = link.axis
        unit = np.flatnonzero(link.axis == 1.0)
        self.k = int(unit[0]) if len(unit) == 1 and np.count_nonzero(link.axis) == 1 else -1
        self.rot0 = link.rot0 if link.has_rot0 else None
        if self.k < 0:
            kz = skew(link.axis)
            self.mat = (
                np.eye(3) + sin_q[:, None, None] * kz + (1.0 - cos_q)[:, None, None] * (kz @ kz)
            )

    def spin(self, w_in: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """w_in + q' z: the hinge's rate (T,) added to an angular velocity (T, 3)."""
        if self.k < 0:
            return w_in + np.outer(qd, self.axis)
        out = w_in.copy()
        out[:, self.k] += qd
        return out

    def spin_acc(
        self, dw_in: np.ndarray, w_in: np.ndarray, qd: np.ndarray, qdd: np.ndarray
    ) -> np.ndarray:
        """dw_in + w_in x q' z + q'' z: the hinge's part of the angular acceleration."""
        if self.k < 0:
            return dw_in + np.outer(qd, 1.0) * (w_in @ skew(self.axis)) + np.outer(qdd, self.axis)
        i, j = (self.k + 1) % 3, (self.k + 2) % 3
        out = dw_in.copy()
        # w x e_k has w_j in component i and -w_i in component j
        out[:, i] += qd * w_in[:, j]
        out[:, j] -= qd * w_in[:, i]
        out[:, self.k] += qdd
        return out

    def torque(self, n: np.ndarray) -> np.ndarray:
        """(T,) z . n: the hinge's torque from the moment on its link (eq 7)."""
        return n @ self.axis if self.k < 0 else n[:, self.k]

    def to_child(self, v: np.ndarray) -> np.ndarray:
        """R^T v: a vector of link i-1's frame in link i's frame."""
        if self.rot0 is not None:
            v = v @ self.rot0  # R0^T v, row-wise
        if self.k < 0:
            return np.einsum("tji,tj->ti", self.mat, v)
        i, j = (self.k + 1) % 3, (self.k + 2) % 3
        out = v.copy()
        out[:, i] = self.c * v[:, i] + self.s * v[:, j]
        out[:, j] = self.c * v[:, j] - self.s * v[:, i]
        return out

    def to_parent(self, v: np.ndarray) -> np.ndarray:
        """R v: a vector of link i's frame in link i-1's frame."""
        if self.k < 0:
            out = np.einsum("tij,tj->ti", self.mat, v)
        else:
            i, j = (self.k + 1) % 3, (self.k + 2) % 3
            out = v.copy()
            out[:, i] = self.c * v[:, i] - self.s * v[:, j]
            out[:, j] = self.s * v[:, i] + self.c * v[:, j]
        return out if self.rot0 is None else out @ self.rot0.T


def inverse_dynamics(
    model: BranchModel,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qacc: np.ndarray,
    fixed_base: bool = False,
) -> np.ndarray:
    """Joint forces of eq 9 for a batch of states, by the branch Newton-Euler method.

    Args:
        model: the tree robot (:func:`branch_model`).
        qpos: (T, nq) poses (root position m, quaternion w x y z, hinge angles rad).
        qvel: (T, nv) velocities (root linear world m/s, angular pelvis rad/s, rad/s).
        qacc: (T, nv) accelerations (m/s^2, rad/s^2), the derivatives of ``qvel``.
        fixed_base: hold the pelvis at its recorded pose (eq 3); the root's velocity and
            acceleration in ``qvel``/``qacc`` are then ignored.

    Returns:
        (T, nv) generalised forces: root force (N, world axes), root moment about the
        pelvis origin (N m, pelvis axes), then one torque per hinge (N m).
    """
    qpos = np.atleast_2d(np.asarray(qpos, dtype=np.float64))
    qvel = np.atleast_2d(np.asarray(qvel, dtype=np.float64))
    qacc = np.atleast_2d(np.asarray(qacc, dtype=np.float64))
    t = len(qpos)
    if qpos.shape != (t, model.nq) or qvel.shape != (t, model.nv) or qacc.shape != (t, model.nv):
        raise InputError(
            f"states must be qpos (T, {model.nq}), qvel and qacc (T, {model.nv}); got "
            f"{qpos.shape}, {qvel.shape}, {qacc.shape}"
        )
    if t > _CHUNK_FRAMES:
        return np.concatenate([
            inverse_dynamics(model, qpos[s : s + _CHUNK_FRAMES], qvel[s : s + _CHUNK_FRAMES],
                             qacc[s : s + _CHUNK_FRAMES], fixed_base)
            for s in range(0, t, _CHUNK_FRAMES)
        ])  # fmt: skip
    tau = np.zeros((t, model.nv))
    r_base = quat_to_matrix(qpos[:, ROOT_QUAT])
    base = _base_state(model, r_base, qvel, qacc, fixed_base)
    passes = _forward_passes(model, qpos, qvel, qacc, base)
    f_base, n_base = _backward_passes(model, passes, base, tau)
    tau[:, ROOT_LINEAR] = np.einsum("tij,tj->ti", r_base, f_base)
    tau[:, ROOT_ANGULAR] = n_base
    return tau


@dataclass
class _LinkStates:
    """What the forward passes leave for the backward pass, per branch and link 0 .. n_k:
    (T, 3) angular velocity ``w``, its rate ``dw`` and linear acceleration ``dv`` (link
    frames), and each link's :class:`HingeTurn` (links 1 .. n_k)."""

    turns: list[list[HingeTurn]]
    w: list[list[np.ndarray]]
    dw: list[list[np.ndarray]]
    dv: list[list[np.ndarray]]


def _base_state(
    model: BranchModel, r_base: np.ndarray, qvel: np.ndarray, qacc: np.ndarray, fixed_base: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq 3: (w0, dw0, dv0) of the base of branch 1, (T, 3) each in pelvis axes; gravity
    enters as the base's acceleration -g."""
    t = len(r_base)
    if fixed_base:
        w0 = np.zeros((t, 3))
        dw0 = np.zeros((t, 3))
        dv0 = np.einsum("tji,j->ti", r_base, -model.gravity)
    else:
        w0 = np.ascontiguousarray(qvel[:, ROOT_ANGULAR])
        dw0 = np.ascontiguousarray(qacc[:, ROOT_ANGULAR])
        dv0 = np.einsum("tji,tj->ti", r_base, qacc[:, ROOT_LINEAR] - model.gravity)
    return w0, dw0, dv0


def _forward_passes(
    model: BranchModel,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qacc: np.ndarray,
    base: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> _LinkStates:
    """The forward passes, branch by branch: w, dw, dv of links 0 .. n_k of every branch
    (each further branch starts from its parent link's state through B^k, eqs 4-6)."""
    # one cos and sin per hinge and frame, rows contiguous for the per-link work
    angles = qpos[:, model.qpos_adr].T
    cos_q, sin_q = np.cos(angles), np.sin(angles)
    qd_all = np.ascontiguousarray(qvel[:, model.dof_adr].T)
    qdd_all = np.ascontiguousarray(qacc[:, model.dof_adr].T)
    out = _LinkStates([], [], [], [])
    w, dw, dv = out.w, out.dw, out.dv
    row = 0  # the link's row in cos_q, sin_q, qd_all, qdd_all
    for br in model.branches:
        if br.cob == 0:
            wk, dwk, dvk = [base[0]], [base[1]], [base[2]]
        else:
            # eqs 4-6: the parent link's state carried into this branch's base frame
            wp, dwp, dvp = w[br.cob - 1][br.col], dw[br.cob - 1][br.col], dv[br.cob - 1][br.col]
            s_p = skew(br.B_p)
            a = dvp + dwp @ s_p + _cross(wp, wp @ s_p)
            wk, dwk, dvk = [wp @ br.B_R], [dwp @ br.B_R], [a @ br.B_R]  # B_R^T x, row-wise
        tk = []
        for i, link in enumerate(br.links, start=1):
            turn = HingeTurn(link, cos_q[row], sin_q[row])
            qd, qdd = qd_all[row], qdd_all[row]
            row += 1
            tk.append(turn)
            w_in = turn.to_child(wk[i - 1])
            wk.append(turn.spin(w_in, qd))
            dwk.append(turn.spin_acc(turn.to_child(dwk[i - 1]), w_in, qd, qdd))
            a = dvk[i - 1]
            if link.has_offset:
                wprev = wk[i - 1]
                a = a + dwk[i - 1] @ link.pos_skew + _cross(wprev, wprev @ link.pos_skew)
            dvk.append(turn.to_child(a))
        out.turns.append(tk)
        w.append(wk)
        dw.append(dwk)
        dv.append(dvk)
    return out


def _link_wrench(
    mass: float,
    com: np.ndarray,
    inertia: np.ndarray,
    wi: np.ndarray,
    dwi: np.ndarray,
    dvi: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Eqs 1-2 for one link: F_i and N_i + c_i x F_i (moment about the link origin)."""
    s_c = skew(com)
    dvc = dvi + dwi @ s_c + _cross(wi, wi @ s_c)
    force = mass * dvc
    moment = dwi @ inertia.T + _cross(wi, wi @ inertia.T) - force @ s_c
    return force, moment


def _backward_passes(
    model: BranchModel,
    states: _LinkStates,
    base: tuple[np.ndarray, np.ndarray, np.ndarray],
    tau: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The backward passes, branches s .. 1: each hinge's torque into ``tau`` (eq 7), and
    the (T, 3) force and moment the base needs (pelvis axes). A child branch hands its
    base force to link ``col`` of its parent branch through B^k."""
    t = len(tau)
    hanging_f: dict[tuple[int, int], np.ndarray] = {}
    hanging_n: dict[tuple[int, int], np.ndarray] = {}
    f_base = n_base = np.zeros((t, 3))
    for k in range(len(model.branches) - 1, -1, -1):
        br = model.branches[k]
        f, n = _chain_backward(br, k, states, hanging_f, hanging_n, tau)
        # link 0: the base frame of this branch
        first = br.links[0]
        f0 = states.turns[k][0].to_parent(f)
        n0 = states.turns[k][0].to_parent(n)
        if first.has_offset:
            n0 = n0 - f0 @ first.pos_skew
        if br.cob == 0:
            force, moment = _link_wrench(model.base_mass, model.base_com, model.base_inertia, *base)
            f0 = f0 + force
            n0 = n0 + moment
            if (br.number, 0) in hanging_f:
                f0 = f0 + hanging_f.pop((br.number, 0))
                n0 = n0 + hanging_n.pop((br.number, 0))
            f_base, n_base = f_base + f0, n_base + n0
        else:
            f_par = f0 @ br.B_R.T  # B_R f_0, row-wise
            n_par = n0 @ br.B_R.T - f_par @ skew(br.B_p)  # + B_p x B_R f_0
            key = (br.cob, br.col)
            hanging_f[key] = hanging_f.get(key, 0.0) + f_par
            hanging_n[key] = hanging_n.get(key, 0.0) + n_par
    assert not hanging_f, "every branch's force reaches its parent"
    return f_base, n_base


def _chain_backward(
    br: Branch,
    k: int,
    states: _LinkStates,
    hanging_f: dict[tuple[int, int], np.ndarray],
    hanging_n: dict[tuple[int, int], np.ndarray],
    tau: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Links n_k .. 1 of branch ``k`` (0-based): forces and moments from the tip down,
    with the child branches hanging from them; writes each hinge's torque (eq 7) and
    returns the (T, 3) force and moment on link 1 (its frame)."""
    t = len(tau)
    f = np.zeros((t, 3))
    n = np.zeros((t, 3))
    turns = states.turns[k]
    for i in range(len(br.links), 0, -1):
        link = br.links[i - 1]
        if i < len(br.links):
            # the next link's force and moment, from its frame into this one
            f_out = turns[i].to_parent(f)
            n = turns[i].to_parent(n)
            if br.links[i].has_offset:
                n = n - f_out @ br.links[i].pos_skew  # + p x f
            f = f_out
        if link.mass > 0.0:
            force, moment = _link_wrench(
                link.mass, link.com, link.inertia, states.w[k][i], states.dw[k][i],
                states.dv[k][i],
            )  # fmt: skip
            f = f + force
            n = n + moment
        if (br.number, i) in hanging_f:
            f = f + hanging_f.pop((br.number, i))
            n = n + hanging_n.pop((br.number, i))
        tau[:, link.dof] = turns[i - 1].torque(n)  # eq 7
    return f, n
