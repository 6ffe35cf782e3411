"""The body as the patent's branches (【0009】): serial chains of one-hinge links.

:func:`branch_model` cuts a MuJoCo model's tree into branches as
:mod:`bodymodel.dynamics.newton_euler` describes (a branch runs from a link along the
first child of every link; each further child starts a new branch) and tabulates, per
link, what the recursions of eqs 1-9 need: its hinge axis, its fixed offset and rotation
from its parent, its mass, centre of mass and inertia, and where each branch hangs
(``cob``, ``col``) with its transform ``B^k``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import mujoco
import numpy as np

from bodymodel.errors import InputError
from bodymodel.rotations import quat_to_matrix, skew


@dataclass(frozen=True)
class NELink:
    """One revolute link of a branch: one hinge, with the mass it carries.

    Attributes:
        hinge: the MuJoCo joint name.
        qpos_adr: the hinge angle's index in qpos.
        dof: the hinge's index in qvel, qacc and the torques.
        axis: (3,) hinge axis z in the link frame (eq 7's z0).
        rot0: (3, 3) fixed rotation of the link in the previous link's frame, before the
            hinge turns.
        pos: (3,) origin of the link in the previous link's frame (m).
        mass: kg; zero for the first two hinges of a 3-DOF joint.
        com: (3,) centre of mass in the link frame (m).
        inertia: (3, 3) inertia about the centre of mass, link axes (kg m^2).
        segment: the MuJoCo body whose mass this link carries ("" for a massless one).
    """

    hinge: str
    qpos_adr: int
    dof: int
    axis: np.ndarray = field(repr=False)
    rot0: np.ndarray = field(repr=False)
    pos: np.ndarray = field(repr=False)
    mass: float
    com: np.ndarray = field(repr=False)
    inertia: np.ndarray = field(repr=False)
    segment: str

    @cached_property
    def has_offset(self) -> bool:
        return bool(np.any(self.pos != 0.0))

    @cached_property
    def has_rot0(self) -> bool:
        return not np.array_equal(self.rot0, np.eye(3))

    @cached_property
    def pos_skew(self) -> np.ndarray:
        """(3, 3) cross-product matrix of ``pos``."""
        return skew(self.pos)


@dataclass(frozen=True)
class Branch:
    """A serial chain of the tree, one of the branches of 【0009】 (docs/method.md).

    Attributes:
        number: k, 1 .. s; a branch's parent always has a smaller number.
        cob: number of the parent branch (0 for branch 1, which starts at the base).
        col: link of the parent branch this one hangs from (0 = the parent's link 0).
        B_R: (3, 3) rotation of B^k: branch base axes in the parent link frame.
        B_p: (3,) translation of B^k: branch base origin in the parent link frame (m).
        links: links 1 .. n_k.
    """

    number: int
    cob: int
    col: int
    B_R: np.ndarray = field(repr=False)
    B_p: np.ndarray = field(repr=False)
    links: tuple[NELink, ...]


@dataclass(frozen=True)
class BranchModel:
    """The tree robot read from an MjModel: base link, branches, gravity.

    Attributes:
        base: name of the base body (the pelvis, with the free joint).
        base_mass, base_com, base_inertia: the base link's mass properties (kg, m,
            kg m^2, pelvis frame).
        branches: branches 1 .. s.
        gravity: (3,) world gravity (m/s^2).
        nq, nv: sizes of qpos and qvel.
    """

    base: str
    base_mass: float
    base_com: np.ndarray = field(repr=False)
    base_inertia: np.ndarray = field(repr=False)
    branches: tuple[Branch, ...]
    gravity: np.ndarray = field(repr=False)
    nq: int
    nv: int

    @property
    def n_links(self) -> int:
        """Number of revolute links over all branches (one per hinge)."""
        return sum(len(b.links) for b in self.branches)

    @cached_property
    def qpos_adr(self) -> np.ndarray:
        """(n_links,) qpos index of each link's hinge, branches in order."""
        return np.array([link.qpos_adr for br in self.branches for link in br.links])

    @cached_property
    def dof_adr(self) -> np.ndarray:
        """(n_links,) qvel index of each link's hinge, branches in order."""
        return np.array([link.dof for br in self.branches for link in br.links])


def _body_inertia(model: mujoco.MjModel, b: int) -> np.ndarray:
    """Full inertia (3, 3) about the centre of mass in the body frame (kg m^2)."""
    r = quat_to_matrix(model.body_iquat[b])
    return r @ np.diag(model.body_inertia[b]) @ r.T


def branch_model(model: mujoco.MjModel) -> BranchModel:
    """The branches, B^k transforms and link tables of a model (computed once per model).

    The model must be a tree of hinges under one body with a free joint; each body's
    hinges sit at its origin (``jnt_pos`` zero), which is how ``bodymodel.builder``
    makes the body.

    Raises:
        InputError: for a model outside that form.
    """
    base = _check_tree(model)
    children: dict[int, list[int]] = {b: [] for b in range(model.nbody)}
    for b in range(1, model.nbody):
        children[int(model.body_parentid[b])].append(b)
    return BranchModel(
        base=model.body(base).name,
        base_mass=float(model.body_mass[base]),
        base_com=np.array(model.body_ipos[base]),
        base_inertia=_body_inertia(model, base),
        branches=_branches(model, base, children),
        gravity=np.array(model.opt.gravity, dtype=float),
        nq=int(model.nq),
        nv=int(model.nv),
    )


def _check_tree(model: mujoco.MjModel) -> int:
    """The base body (the one with the free joint), after checking the model's form.

    Raises:
        InputError: no or several free joints, a free joint deeper than the world's
            child, a joint that is not a hinge, or a hinge off its body's origin.
    """
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if len(free) != 1:
        raise InputError("the Newton-Euler model needs exactly one free joint (the root)")
    base = int(model.jnt_bodyid[free[0]])
    if model.body_parentid[base] != 0:
        raise InputError("the free joint must be on a child of the world body")
    for j in range(model.njnt):
        if j == free[0]:
            continue
        if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            raise InputError(f"joint {model.joint(j).name!r} is not a hinge")
        if np.any(model.jnt_pos[j] != 0.0):
            raise InputError(f"hinge {model.joint(j).name!r} is not at its body's origin")
    return base


def _hinge_links(
    model: mujoco.MjModel, b: int, first_pos: np.ndarray, first_rot: np.ndarray
) -> list[NELink]:
    """The links of one body: one per hinge, the body's mass on the last one; the first
    carries the body's placement (``first_pos`` m, ``first_rot`` (3, 3)) in its parent."""
    jids = list(range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]))
    if not jids:
        raise InputError(
            f"body {model.body(b).name!r} has no hinge (welded bodies are not supported)"
        )
    out = []
    for n, j in enumerate(jids):
        last = n == len(jids) - 1
        out.append(
            NELink(
                hinge=model.joint(j).name,
                qpos_adr=int(model.jnt_qposadr[j]),
                dof=int(model.jnt_dofadr[j]),
                axis=np.array(model.jnt_axis[j], dtype=float),
                rot0=first_rot if n == 0 else np.eye(3),
                pos=first_pos if n == 0 else np.zeros(3),
                mass=float(model.body_mass[b]) if last else 0.0,
                com=np.array(model.body_ipos[b]) if last else np.zeros(3),
                inertia=_body_inertia(model, b) if last else np.zeros((3, 3)),
                segment=model.body(b).name if last else "",
            )
        )
    return out


def _branches(
    model: mujoco.MjModel, base: int, children: dict[int, list[int]]
) -> tuple[Branch, ...]:
    """The tree cut into branches (【0009】): the first child of a body continues its
    branch, every other child starts a new one, numbered in the order they appear."""
    branches: list[Branch] = []
    # (cob, col, first body) of the branches still to build, in the order they appear
    pending: list[tuple[int, int, int]] = [(0, 0, base)]
    while pending:
        cob, col, start = pending.pop(0)
        number = len(branches) + 1
        links: list[NELink] = []
        if cob == 0:
            # branch 1 starts at the base itself: link 0 is the pelvis, B^1 = identity
            b_rot, b_pos = np.eye(3), np.zeros(3)
        else:
            # B^k carries the child body's fixed placement, so its first hinge is at p = 0
            b_rot, b_pos = quat_to_matrix(model.body_quat[start]), np.array(model.body_pos[start])
            links += _hinge_links(model, start, np.zeros(3), np.eye(3))
        body = start
        while True:
            # the first child continues this branch, every other child starts a new one
            # hanging from this body's last link (link 0 for the base)
            kids = children[body]
            for kid in kids[1:]:
                pending.append((number, len(links), kid))
            if not kids:
                break
            body = kids[0]
            links += _hinge_links(
                model, body, np.array(model.body_pos[body]), quat_to_matrix(model.body_quat[body])
            )
        branches.append(Branch(number, cob, col, b_rot, b_pos, tuple(links)))
    return tuple(branches)
