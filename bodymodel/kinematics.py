"""Forward kinematics over frames: link frames and joint centres in the world."""

from __future__ import annotations

import mujoco
import numpy as np

from bodymodel.body import Body
from bodymodel.skeleton import LINK_NAMES, LINKS

JOINT_CENTRE_NAMES: tuple[str, ...] = tuple(link.joint for link in LINKS)
"""Names of the 11 joint centres (the origin of each link frame; ``root`` is the pelvis)."""


def link_poses(body: Body, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World pose of every link frame for every frame.

    Args:
        body: the compiled body.
        qpos: (T, nq) or (nq,) poses.

    Returns:
        ``(pos, rot)``: (T, 11, 3) link origins (m) and (T, 11, 3, 3) rotation matrices
        (columns are the link axes in world coordinates), links in ``LINK_NAMES`` order.
    """
    q = np.atleast_2d(np.asarray(qpos, dtype=np.float64))
    model = body.model
    data = mujoco.MjData(model)
    ids = np.array([body.link_ids[n] for n in LINK_NAMES])
    pos = np.empty((len(q), len(ids), 3))
    rot = np.empty((len(q), len(ids), 3, 3))
    for t in range(len(q)):
        data.qpos[:] = q[t]
        mujoco.mj_kinematics(model, data)
        pos[t] = data.xpos[ids]
        rot[t] = data.xmat[ids].reshape(-1, 3, 3)
    return pos, rot


def joint_centres(body: Body, qpos: np.ndarray) -> np.ndarray:
    """(T, 11, 3) world positions (m) of the joint centres in ``JOINT_CENTRE_NAMES`` order."""
    return link_poses(body, qpos)[0]


def end_points(body: Body, qpos: np.ndarray) -> dict[str, np.ndarray]:
    """(T, 3) world positions of segment ends that are not joints: wrists, ankles,
    top of the head (m)."""
    pos, rot = link_poses(body, qpos)
    g = body.geometry
    ends = {
        "head_top": ("head", [0.0, 0.0, g.head]),
        "wrist_l": ("forearm_l", [0.0, 0.0, -g.forearm]),
        "wrist_r": ("forearm_r", [0.0, 0.0, -g.forearm]),
        "ankle_l": ("shank_l", [0.0, 0.0, -g.shank]),
        "ankle_r": ("shank_r", [0.0, 0.0, -g.shank]),
    }
    out = {}
    for name, (link, local) in ends.items():
        i = LINK_NAMES.index(link)
        out[name] = pos[:, i] + rot[:, i] @ np.asarray(local)
    return out
