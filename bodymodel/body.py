"""The compiled body: a MuJoCo model plus the tables that name its parts."""

from __future__ import annotations

from functools import lru_cache

import mujoco
import numpy as np

import bodymodel.anthropometry as anth
from bodymodel.anthropometry import BodyParams
from bodymodel.builder import build_spec
from bodymodel.errors import InputError
from bodymodel.skeleton import (
    DOF_NAMES,
    HINGE_DOF,
    HINGE_NAMES,
    HINGE_QPOS,
    LEVELS,
    LINK_NAMES,
    LINKS,
    NQ,
    NV,
    QPOS_NAMES,
)


class Body:
    """The 30-DOF cylinder body of one subject, compiled.

    Attributes:
        params: stature, mass and sex.
        model: the compiled ``mujoco.MjModel`` (floor, lights, the body).
        geometry: segment lengths and joint placement (m).
        link_ids: MuJoCo body id of each link name.
        levels: hierarchy level (0-3) of each link name.
    """

    def __init__(self, params: BodyParams | None = None) -> None:
        self.params = params or BodyParams()
        self.spec = build_spec(self.params)
        self.model: mujoco.MjModel = self.spec.compile()
        self.geometry = anth.geometry(self.params)
        self.link_ids = {
            name: mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
            for name in LINK_NAMES
        }
        self.levels = dict(LEVELS)
        assert self.model.nq == NQ and self.model.nv == NV
        # hinges are added in HINGE_NAMES order, so qpos HINGES and qvel HINGE_DOFS follow it
        for i, hinge in enumerate(HINGE_NAMES):
            jid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, hinge)
            assert self.model.jnt_qposadr[jid] == HINGE_QPOS + i
            assert self.model.jnt_dofadr[jid] == HINGE_DOF + i

    link_names = LINK_NAMES
    hinge_names = HINGE_NAMES
    qpos_names = QPOS_NAMES
    dof_names = DOF_NAMES
    links = LINKS

    @property
    def total_mass(self) -> float:
        """Sum of the link masses (kg)."""
        return float(self.model.body_mass.sum())

    def dof_link(self) -> np.ndarray:
        """(nv,) index into ``LINK_NAMES`` of the link each dof moves."""
        bodies = self.model.dof_bodyid
        return np.array([LINK_NAMES.index(self.model.body(b).name) for b in bodies])

    def standing_qpos(self) -> np.ndarray:
        """(nq,) pose standing upright at zero angles, feet on the floor."""
        q = np.zeros(NQ)
        q[2] = self.geometry.standing_pelvis_height
        q[3] = 1.0
        return q

    def hinge_index(self, name: str) -> int:
        """Index of a hinge in the 30-vector of angles.

        Raises:
            InputError: naming the valid hinges when ``name`` is unknown.
        """
        try:
            return HINGE_NAMES.index(name)
        except ValueError:
            raise InputError(
                f"unknown hinge {name!r}; valid names are {', '.join(HINGE_NAMES)}"
            ) from None


@lru_cache(maxsize=8)
def get_body(params: BodyParams | None = None) -> Body:
    """A shared compiled body for ``params`` (do not modify its model)."""
    return Body(params)
