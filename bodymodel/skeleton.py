"""The fixed skeleton table of the patent's 30-DOF cylinder body (【0008】, Fig. 2, docs/method.md).

Eleven links, ten 3-DOF joints (three hinges each, about the link's own x, y, z axes in
that order) and a free joint ``root`` on the pelvis. At zero angles every link frame is
aligned with the world: x forward, y to the body's left, z up, so that for every link
``<joint>_x`` tilts sideways (abduction, lateral bend), ``<joint>_y`` bends forward or
back (flexion), ``<joint>_z`` twists about the long axis of an upright or hanging segment.

Levels follow 【0014】: the pelvis is level 0, links hanging from level k are level k+1.
These names are part of the file formats and must not change.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Link:
    """One rigid link of the body.

    Attributes:
        name: MuJoCo body name.
        parent: name of the parent link, ``None`` for the pelvis.
        joint: name of the 3-DOF joint that connects the link to its parent (``root``
            for the pelvis, whose joint is free).
        level: hierarchy level 0-3 of 【0014】.
    """

    name: str
    parent: str | None
    joint: str
    level: int


LINKS: tuple[Link, ...] = (
    Link("pelvis", None, "root", 0),
    Link("torso", "pelvis", "torso", 1),
    Link("head", "torso", "neck", 2),
    Link("upper_arm_l", "torso", "shoulder_l", 2),
    Link("forearm_l", "upper_arm_l", "elbow_l", 3),
    Link("upper_arm_r", "torso", "shoulder_r", 2),
    Link("forearm_r", "upper_arm_r", "elbow_r", 3),
    Link("thigh_l", "pelvis", "hip_l", 1),
    Link("shank_l", "thigh_l", "knee_l", 2),
    Link("thigh_r", "pelvis", "hip_r", 1),
    Link("shank_r", "thigh_r", "knee_r", 2),
)
"""Links in MuJoCo body order (depth first, as the builder adds them)."""

LINK_NAMES: tuple[str, ...] = tuple(link.name for link in LINKS)
LINK_BY_NAME: dict[str, Link] = {link.name: link for link in LINKS}
ROOT_JOINT = "root"
JOINT_NAMES: tuple[str, ...] = tuple(link.joint for link in LINKS[1:])
"""The ten 3-DOF joints, in model order."""
AXES = ("x", "y", "z")
HINGE_NAMES: tuple[str, ...] = tuple(f"{j}_{a}" for j in JOINT_NAMES for a in AXES)
"""The 30 hinge names, in qpos order after the root's 7 numbers."""
LEVELS: dict[str, int] = {link.name: link.level for link in LINKS}
LINK_OF_JOINT: dict[str, str] = {link.joint: link.name for link in LINKS}

NQ = 7 + len(HINGE_NAMES)
"""qpos size: root position (3, m), root quaternion (4, w x y z), 30 hinge angles (rad)."""
NV = 6 + len(HINGE_NAMES)
"""qvel size: root linear velocity (3, world frame), angular velocity (3, pelvis frame),
30 hinge rates."""

ROOT_POS = slice(0, 3)
"""qpos: the root's position (m, world)."""
ROOT_QUAT = slice(3, 7)
"""qpos: the root's orientation, a unit quaternion (w, x, y, z)."""
HINGE_QPOS = 7
"""qpos index of the first hinge: hinge ``i`` of ``HINGE_NAMES`` is ``qpos[HINGE_QPOS + i]``."""
HINGES = slice(HINGE_QPOS, NQ)
"""qpos: the 30 hinge angles (rad), ``HINGE_NAMES`` order."""
ROOT_LINEAR = slice(0, 3)
"""qvel: the root's linear velocity (m/s, world); in torques, the root force (N)."""
ROOT_ANGULAR = slice(3, 6)
"""qvel: the root's angular velocity (rad/s, pelvis frame); in torques, the root moment."""
HINGE_DOF = 6
"""qvel index of the first hinge: ``qvel[HINGE_DOF + i]``, so ``qpos index = dof + 1``."""
HINGE_DOFS = slice(HINGE_DOF, NV)
"""qvel: the 30 hinge rates (rad/s); in torques, the hinge torques (N m)."""

QPOS_NAMES: tuple[str, ...] = (
    "root_x", "root_y", "root_z", "root_qw", "root_qx", "root_qy", "root_qz", *HINGE_NAMES
)  # fmt: skip
DOF_NAMES: tuple[str, ...] = (
    "root_vx", "root_vy", "root_vz", "root_wx", "root_wy", "root_wz", *HINGE_NAMES
)  # fmt: skip


def links_at_level(level: int) -> tuple[str, ...]:
    """Names of the links at one hierarchy level (0-3), in model order."""
    return tuple(link.name for link in LINKS if link.level == level)


def hinge_slice(joint: str) -> slice:
    """Slice of a joint's three hinges in the 30-vector of hinge angles.

    Raises:
        KeyError: for an unknown joint name.
    """
    i = JOINT_NAMES.index(joint)
    return slice(3 * i, 3 * i + 3)
