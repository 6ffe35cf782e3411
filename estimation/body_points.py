"""The body points that a pose model's landmarks name, on the 30-DOF body.

A pose model (MediaPipe's BlazePose, :mod:`estimation.realvideo.blazepose`) gives 33
landmarks per person; 13 of them are points of our body: the head (the ears' midpoint),
shoulders, elbows, wrists, hips, knees and ankles (:data:`BODY_POINTS`). Each sits on one
link at a share of its length, so its world position follows from the link's frame.
The keyframe fit (:mod:`estimation.realvideo.keyframe_fit`), the landmark term
(:mod:`estimation.refine.terms.landmark`) and the synthetic landmarks
(:mod:`estimation.synthetic.synth`) all use these points.
"""

from __future__ import annotations

import mujoco
import numpy as np

from bodymodel.body import Body
from bodymodel.errors import InputError
from bodymodel.skeleton import LINK_NAMES

N_LANDMARKS = 33
"""MediaPipe's pose landmarks (BlazePose topology)."""

BODY_POINTS: dict[str, tuple[tuple[int, ...], str, float]] = {
    # name: (landmark indices averaged, link, position along the link's z as a share of
    # its length: 0 is the joint at its top, -1 its far end; +share for the head)
    "head": ((7, 8), "head", 0.6),  # the ears' midpoint
    "shoulder_l": ((11,), "upper_arm_l", 0.0),
    "shoulder_r": ((12,), "upper_arm_r", 0.0),
    "elbow_l": ((13,), "forearm_l", 0.0),
    "elbow_r": ((14,), "forearm_r", 0.0),
    "wrist_l": ((15,), "forearm_l", -1.0),
    "wrist_r": ((16,), "forearm_r", -1.0),
    "hip_l": ((23,), "thigh_l", 0.0),
    "hip_r": ((24,), "thigh_r", 0.0),
    "knee_l": ((25,), "shank_l", 0.0),
    "knee_r": ((26,), "shank_r", 0.0),
    "ankle_l": ((27,), "shank_l", -1.0),
    "ankle_r": ((28,), "shank_r", -1.0),
}
"""The body points fitted, each to the mean of one or two landmarks."""

POINT_NAMES: tuple[str, ...] = tuple(BODY_POINTS)

BONES: tuple[tuple[str, str], ...] = (
    ("shoulder_l", "elbow_l"), ("elbow_l", "wrist_l"), ("shoulder_r", "elbow_r"),
    ("elbow_r", "wrist_r"), ("hip_l", "knee_l"), ("knee_l", "ankle_l"), ("hip_r", "knee_r"),
    ("knee_r", "ankle_r"), ("shoulder_r", "shoulder_l"), ("hip_r", "hip_l"),
    ("hip_l", "shoulder_l"), ("hip_r", "shoulder_r"),
)  # fmt: skip
"""Point pairs whose directions the 3D landmarks constrain (the last four: the trunk)."""


_LINK_LENGTH = {"head": "head", "upper_arm_l": "upper_arm", "upper_arm_r": "upper_arm",
                "forearm_l": "forearm", "forearm_r": "forearm", "thigh_l": "thigh",
                "thigh_r": "thigh", "shank_l": "shank", "shank_r": "shank"}  # fmt: skip


def landmark_targets(landmarks: np.ndarray, confidence: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Per body point the landmark target and its confidence.

    Args:
        landmarks: (..., 33, D) landmark coordinates (pixels, or metres for 3D ones).
        confidence: (..., 33) their confidence in [0, 1] (NaN landmarks count 0).

    Returns:
        ``(targets, conf)``: (..., 13, D) means of each point's landmarks and (..., 13)
        the least confidence among them.
    """
    lm = np.asarray(landmarks, dtype=np.float64)
    c = np.nan_to_num(np.asarray(confidence, dtype=np.float64), nan=0.0)
    if lm.shape[-2] != N_LANDMARKS or c.shape != lm.shape[:-1]:
        raise InputError(f"landmarks must be (..., {N_LANDMARKS}, D) with confidence (..., "
                         f"{N_LANDMARKS}), got {lm.shape} and {c.shape}")  # fmt: skip
    targets = np.stack([lm[..., list(idx), :].mean(-2) for idx, _, _ in BODY_POINTS.values()], -2)
    conf = np.stack([c[..., list(idx)].min(-1) for idx, _, _ in BODY_POINTS.values()], -1)
    conf = np.where(np.isfinite(targets).all(-1), conf, 0.0)
    return targets, conf


def bone_directions(world: np.ndarray, conf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions of ``BONES`` from 3D landmarks and their weights.

    Args:
        world: (..., 33, 3) the model's 3D landmarks (m, camera axes; NaN where missing).
        conf: (..., 13) the body points' confidences (0: not used).

    Returns:
        ``(directions, weight)``: (..., B, 3) unit vectors (0 where missing) and (..., B)
        the square root of the least confidence of each bone's two ends (0 where missing).
    """
    pts, _ = landmark_targets(world, np.ones(np.shape(world)[:-1]))
    a = np.array([POINT_NAMES.index(i) for i, _ in BONES])
    b = np.array([POINT_NAMES.index(j) for _, j in BONES])
    vec = pts[..., b, :] - pts[..., a, :]
    norm = np.linalg.norm(vec, axis=-1, keepdims=True)
    ok = np.isfinite(vec).all(-1) & (norm[..., 0] > 1e-6)
    dirs = np.where(ok[..., None], vec / np.where(ok[..., None], norm, 1.0), 0.0)
    c = np.asarray(conf, dtype=np.float64)
    weight = np.where(ok, np.sqrt(np.minimum(c[..., a], c[..., b])), 0.0)
    return dirs, weight


def point_offsets(body: Body) -> tuple[np.ndarray, np.ndarray]:
    """Where the body points sit: ``(links, offsets)``, (13,) each.

    ``links`` are indices into ``LINK_NAMES`` of the link carrying each point of
    ``POINT_NAMES`` and ``offsets`` the point's position along that link's z axis from
    its origin (m): 0 at the joint, minus the length at a limb's far end.
    """
    g = body.geometry
    links = np.array([LINK_NAMES.index(link) for _, link, _ in BODY_POINTS.values()])
    offsets = np.array([share * getattr(g, _LINK_LENGTH[link]) if share else 0.0
                        for _, link, share in BODY_POINTS.values()])  # fmt: skip
    return links, offsets


class BodyPoints:
    """World positions of the body points for one pose (one MjData, reused)."""

    def __init__(self, body: Body) -> None:
        self.body = body
        self.data = mujoco.MjData(body.model)
        links, self.offset = point_offsets(body)
        self.ids = np.array([body.link_ids[LINK_NAMES[i]] for i in links])

    def __call__(self, qpos: np.ndarray) -> np.ndarray:
        """(13, 3) world positions (m) of ``POINT_NAMES`` at a (37,) pose."""
        self.data.qpos[:] = qpos
        mujoco.mj_kinematics(self.body.model, self.data)
        pos = self.data.xpos[self.ids]
        z = self.data.xmat[self.ids].reshape(-1, 3, 3)[:, :, 2]
        return pos + self.offset[:, None] * z


def body_points(body: Body, qpos: np.ndarray) -> np.ndarray:
    """(K, 13, 3) world positions (m) of ``POINT_NAMES`` at (K, 37) poses (or one (37,))."""
    pts = BodyPoints(body)
    return np.stack([pts(q) for q in np.atleast_2d(qpos)])
