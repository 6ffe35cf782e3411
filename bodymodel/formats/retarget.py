"""Retarget mocap (BVH, ASF/AMC) onto our body: our proportions, the source's orientations.

Steps (:func:`retarget`):

1. Facing. From the source's rest pose, the hip line (right hip -> left hip) and the
   spine (mid-hip -> neck) give its body frame ``B`` (columns forward, left, up). The
   whole source world is turned about the vertical so that the rest pose faces our +x
   (a source whose spine is more than 45 deg off the vertical, a Z-up file, is turned by
   ``B^T`` as a whole). A source facing any way at rest therefore moves the same way
   relative to its own front.
2. Segments. For each of our 11 links the name map (:mod:`bodymodel.formats.name_maps`) gives
   the source's proximal and distal joints and a twist bone. Our segment's rest frame in
   the source's world is ``R_align B``, where ``R_align`` is the minimal rotation taking
   our rest segment direction (expressed in ``B``) onto the source's rest direction (a
   T-pose arm becomes our arm abducted by 90 deg). At frame t it is ``R_corr(t) dR(t)
   R_align B`` with ``dR(t) = G(t) G_rest^T`` of the twist bone, and ``R_corr`` the
   minimal rotation taking the resulting segment direction onto the source's actual
   proximal -> distal direction (needed where several source bones make one of ours).
   The pelvis's "direction" is its hip line.
   2b. Hinge axes. Conventions differ in where a limb's zero twist is (CMU's humerus
   frame is turned 30 deg about the arm), which would show an elbow's bending as a
   carrying angle. Where an elbow or knee bends (more than 15 deg in 10 % of the
   frames), the upper arm and forearm (thigh and shank) are turned together about their
   long axis so that the dominant axis of the joint's rotation (first singular vector of
   its rotation vectors) is our y. Directions do not change; only the zero of the
   shoulder's (hip's) axial rotation moves. This step is ours, not the patent's.
3. Joint angles. ``R_parent^T R_child = Rx(a) Ry(b) Rz(c)`` (our hinge order). Of the two
   Euler solutions, each frame takes the one nearer the joint's range centre (knees and
   elbows flex past 90 deg, where the principal branch of asin fails); then angles are
   unwrapped over time and shifted by whole turns towards the range centre.
4. Root. The pelvis orientation is the source hips bone's (with the rest alignment); its
   position is the source's mid-hip point times ``scale = (our thigh + shank) / (source
   hip->knee + knee->ankle)``, so lengths and units cancel. Heights: the source's floor is
   unknown, so the vertical offset is chosen such that the lowest ankle over the whole
   clip is at our ankle height (the foot flat on the floor at its lowest). A ``native``
   map (our own BVH export) keeps the height as it is and skips step 2b.
5. Quality. Per segment, the angle between the source bone (proximal -> distal
   positions) and our segment (joint centres from our forward kinematics), mean and max
   over frames (deg). Step 2 ends on the source's directions, so these are zero up to
   rounding when the joint angles and forward kinematics are right (they check steps 3
   and 4); the size of the step-2 correction, reported beside them, shows how far the
   source bends inside one of our segments (a spine of three bones, a neck of two).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import bodymodel.kinematics as kinematics
from bodymodel.anthropometry import BodyParams
from bodymodel.body import Body, get_body
from bodymodel.errors import InputError
from bodymodel.fileio import require_file
from bodymodel.formats.name_maps import NameMap, get_map
from bodymodel.formats.source_skeleton import SourceSkeleton
from bodymodel.motion import Motion
from bodymodel.ranges import joint_range_deg
from bodymodel.rotations import angle_between_deg, euler_xyz, min_rotation, unit, wrap_angle
from bodymodel.skeleton import HINGE_QPOS, LINK_NAMES, LINKS, NQ, ROOT_POS, ROOT_QUAT

# each link's rest direction in its own frame (proximal -> distal; the pelvis: hip line)
_REST_DIR = {
    "pelvis": (0.0, 1.0, 0.0),
    "torso": (0.0, 0.0, 1.0),
    "head": (0.0, 0.0, 1.0),
}
_VERTICAL_TOLERANCE_DEG = 45.0


def _rest_dir(link: str) -> np.ndarray:
    return np.array(_REST_DIR.get(link, (0.0, 0.0, -1.0)))


@dataclass(frozen=True)
class RetargetQuality:
    """Angle between each source bone and our segment (deg), over frames.

    Attributes:
        segments: our link names (11).
        mean_deg: (11,) mean angle per segment.
        max_deg: (11,) largest angle per segment.
        correction_mean_deg: (11,) mean angle of the direction correction (step 2):
            how far the twist bone's own rotation missed the source segment (nonzero
            where several source bones make one of ours, such as a spine).
        correction_max_deg: (11,) its largest value.
    """

    segments: tuple[str, ...]
    mean_deg: np.ndarray = field(repr=False)
    max_deg: np.ndarray = field(repr=False)
    correction_mean_deg: np.ndarray = field(repr=False)
    correction_max_deg: np.ndarray = field(repr=False)

    def table(self) -> str:
        """A plain-text table, one row per segment."""
        rows = [f"{'segment':<12} {'mean deg':>9} {'max deg':>9} {'corr mean':>10} {'corr max':>9}"]
        for k, name in enumerate(self.segments):
            rows.append(
                f"{name:<12} {self.mean_deg[k]:9.3f} {self.max_deg[k]:9.3f} "
                f"{self.correction_mean_deg[k]:10.3f} {self.correction_max_deg[k]:9.3f}"
            )
        rows.append(
            "mean/max: angle between the source bone and our segment; corr: the direction "
            "correction the twist bone needed"
        )
        return "\n".join(rows)

    def worst(self) -> tuple[float, float]:
        """(largest mean, largest max) over segments (deg)."""
        return float(np.max(self.mean_deg)), float(np.max(self.max_deg))


@dataclass(frozen=True)
class ImportResult:
    """What :func:`import_motion` gives.

    Attributes:
        motion: the retargeted motion on our body.
        quality: per-segment direction errors.
        map_name: the name map used.
        scale: our leg length over the source's (m per source unit).
        source: the source skeleton (in our Z-up world, turned to face +x).
        limb_turns_deg: the turn of step 2b per upper arm and thigh (deg).
    """

    motion: Motion
    quality: RetargetQuality
    map_name: str
    scale: float
    source: SourceSkeleton = field(repr=False)
    limb_turns_deg: dict[str, float] = field(default_factory=dict)


def body_frame(rest_pos: np.ndarray, hip_r: int, hip_l: int, neck: int) -> np.ndarray:
    """(3, 3) rest body frame of a source: columns forward, left, up."""
    left = unit(rest_pos[hip_l] - rest_pos[hip_r])
    up = rest_pos[neck] - 0.5 * (rest_pos[hip_l] + rest_pos[hip_r])
    up = unit(up - np.dot(up, left) * left)
    if np.linalg.norm(left) < 0.5 or np.linalg.norm(up) < 0.5:
        raise InputError("the source's rest pose has no hip line or spine (hips and neck coincide)")
    return np.column_stack([np.cross(left, up), left, up])


def facing_rotation(b: np.ndarray) -> np.ndarray:
    """(3, 3) world rotation turning a rest body frame ``b`` to face +x (see step 1)."""
    up = b[:, 2]
    if np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0))) > _VERTICAL_TOLERANCE_DEG:
        return b.T
    fwd = b[:, 0]
    yaw = np.arctan2(fwd[1], fwd[0])
    return Rotation.from_rotvec([0.0, 0.0, -yaw]).as_matrix()


def _segment_rotations(skel: SourceSkeleton, roles: dict[str, tuple[int, int, int]], b: np.ndarray):
    """Global (T, 3, 3) rotation of each of our links, the source directions (T, 3) and
    the angle of each direction correction (T,) in deg."""
    rots, dirs, corr = {}, {}, {}
    for link in LINK_NAMES:
        prox, dist, twist = roles[link]
        d_ours = _rest_dir(link)
        s_rest = skel.rest_pos[dist] - skel.rest_pos[prox]
        if np.linalg.norm(s_rest) < 1e-9:
            raise InputError(
                f"source joints {skel.names[prox]!r} and {skel.names[dist]!r} of segment {link} coincide"
            )
        rest_frame = min_rotation(b @ d_ours, s_rest) @ b
        delta = skel.rot[:, twist] @ skel.rest_rot[twist].T
        r = delta @ rest_frame
        s_t = unit(skel.pos[:, dist] - skel.pos[:, prox])
        d_t = r @ d_ours
        corr[link] = angle_between_deg(d_t, s_t)
        r = min_rotation(d_t, s_t) @ r
        rots[link] = r
        dirs[link] = s_t
    return rots, dirs, corr


def _calibrate_hinges(rots: dict[str, np.ndarray]) -> dict[str, float]:
    """Turn each upper arm and forearm (thigh and shank) about their long axis so that the
    elbow (knee) bends about our y axis; updates ``rots`` in place (step 2b).

    Returns:
        The turn applied per upper arm and thigh (deg): 0 where the joint bends less
        than 15 deg in 90 % of the frames or mostly twists (its axis cannot be seen).
    """
    applied = {}
    for side in ("l", "r"):
        for parent, child, target in (
            (f"upper_arm_{side}", f"forearm_{side}", (0.0, -1.0)),  # elbow flexion is -y
            (f"thigh_{side}", f"shank_{side}", (0.0, 1.0)),  # knee flexion is +y
        ):
            local = np.swapaxes(rots[parent], 1, 2) @ rots[child]
            rv = Rotation.from_matrix(local).as_rotvec()
            applied[parent] = 0.0
            if np.percentile(np.linalg.norm(rv, axis=1), 90) < np.deg2rad(15.0):
                continue
            axis = np.linalg.svd(rv, full_matrices=False)[2][0]
            if np.mean(rv @ axis) < 0:
                axis = -axis
            if np.hypot(axis[0], axis[1]) < 0.5:
                continue  # the joint mostly twists: nothing to align
            phi = np.arctan2(axis[1], axis[0]) - np.arctan2(target[1], target[0])
            turn = Rotation.from_rotvec([0.0, 0.0, phi]).as_matrix()
            rots[parent] = rots[parent] @ turn
            rots[child] = rots[child] @ turn
            applied[parent] = float(np.degrees(wrap_angle(phi)))
    return applied


def _leg_length(skel: SourceSkeleton, roles: dict[str, tuple[int, int, int]]) -> float:
    total = []
    for side in ("l", "r"):
        for seg in ("thigh", "shank"):
            prox, dist, _ = roles[f"{seg}_{side}"]
            total.append(np.linalg.norm(skel.rest_pos[dist] - skel.rest_pos[prox]))
    return 0.5 * float(sum(total))


def our_directions(body: Body, qpos: np.ndarray) -> dict[str, np.ndarray]:
    """(T, 3) unit direction of each of our segments by forward kinematics."""
    pos, _ = kinematics.link_poses(body, qpos)
    ends = kinematics.end_points(body, qpos)
    at = {n: pos[:, i] for i, n in enumerate(LINK_NAMES)}
    far = {
        "pelvis": at["thigh_l"],
        "torso": at["head"],
        "head": ends["head_top"],
        "forearm_l": ends["wrist_l"],
        "forearm_r": ends["wrist_r"],
        "shank_l": ends["ankle_l"],
        "shank_r": ends["ankle_r"],
    }
    child = {
        link.parent: link.name for link in LINKS[1:] if link.name.startswith(("forearm", "shank"))
    }
    out = {}
    for n in LINK_NAMES:
        near = at["thigh_r"] if n == "pelvis" else at[n]
        end = far[n] if n in far else at[child[n]]
        out[n] = unit(end - near)
    return out


def retarget(
    skel: SourceSkeleton,
    name_map: NameMap,
    body: BodyParams | None = None,
    calibrate: bool = True,
) -> ImportResult:
    """Retarget a source skeleton's motion onto our body (steps in the module docstring).

    Args:
        skel: the source skeleton and its motion.
        name_map: which source joints drive which of our segments.
        body: our subject (the default body if None).
        calibrate: align elbow and knee bending with our hinge axes (step 2b).

    Returns:
        The motion, its quality, the map's name, the scale and the turned source.
    """
    params = body or BodyParams()
    our = get_body(params)
    roles, missing = name_map.resolve(skel)
    if missing:
        raise InputError(
            f"name map {name_map.name!r} does not fit the file: missing {', '.join(missing)}"
        )
    hip_r, hip_l, _ = roles["pelvis"]
    neck = roles["torso"][1]
    skel = skel.rotated(facing_rotation(body_frame(skel.rest_pos, hip_r, hip_l, neck)))
    b = body_frame(skel.rest_pos, hip_r, hip_l, neck)
    rots, src_dirs, corrections = _segment_rotations(skel, roles, b)
    turns = _calibrate_hinges(rots) if calibrate and not name_map.native else {}

    t = skel.n_frames
    qpos = np.zeros((t, NQ))
    qpos[:, ROOT_QUAT] = Rotation.from_matrix(rots["pelvis"]).as_quat(scalar_first=True)
    for k, link in enumerate(LINKS[1:]):
        local = np.swapaxes(rots[link.parent], 1, 2) @ rots[link.name]
        hinges = [f"{link.joint}_{a}" for a in "xyz"]
        centre = np.deg2rad([np.mean(joint_range_deg(h)) for h in hinges])
        qpos[:, HINGE_QPOS + 3 * k : HINGE_QPOS + 3 * k + 3] = euler_xyz(local, centre)

    g = our.geometry
    scale = (g.thigh + g.shank) / _leg_length(skel, roles)
    qpos[:, ROOT_POS] = 0.5 * (skel.pos[:, hip_l] + skel.pos[:, hip_r]) * scale
    if not name_map.native:
        ends = kinematics.end_points(our, qpos)
        lowest = min(ends["ankle_l"][:, 2].min(), ends["ankle_r"][:, 2].min())
        qpos[:, 2] += g.ankle_height - lowest
    motion = Motion.from_qpos(qpos, skel.fps, params)

    ours = our_directions(our, motion.qpos)
    mean, worst = [], []
    for link in LINK_NAMES:
        ang = angle_between_deg(ours[link], src_dirs[link])
        mean.append(ang.mean())
        worst.append(ang.max())
    quality = RetargetQuality(
        LINK_NAMES,
        np.array(mean),
        np.array(worst),
        np.array([corrections[n].mean() for n in LINK_NAMES]),
        np.array([corrections[n].max() for n in LINK_NAMES]),
    )
    return ImportResult(motion, quality, name_map.name, float(scale), skel, turns)


def read_source(
    path: str | os.PathLike, asf: str | os.PathLike | None = None, amc_fps: float | None = None
):
    """The source skeleton of a ``.bvh`` or an ``.amc`` (with its ``.asf``)."""
    p = require_file(path)
    ext = p.suffix.lower()
    if ext == ".bvh":
        from bodymodel.formats.bvh import read_bvh

        return read_bvh(p)
    if ext == ".amc":
        from bodymodel.formats.acclaim import CMU_FPS, read_acclaim

        if asf is None:
            guess = p.with_suffix(".asf")
            if not guess.exists():
                raise InputError(f"{p}: an AMC file needs its skeleton: pass --asf FILE.asf")
            asf = guess
        return read_acclaim(p, asf, amc_fps or CMU_FPS)
    raise InputError(
        f"cannot import {ext or '(no extension)'!r} files ({p}); use .bvh or .amc with --asf"
    )


def import_motion(
    path: str | os.PathLike,
    asf: str | os.PathLike | None = None,
    name_map: str | os.PathLike | NameMap | None = None,
    fps: float | None = None,
    body: BodyParams | None = None,
    max_frames: int | None = None,
    source_fps: float | None = None,
    calibrate: bool = True,
) -> ImportResult:
    """Import a BVH or ASF/AMC file as a motion of our body.

    Args:
        path: ``.bvh``, or ``.amc`` (its ``.asf`` beside it or given as ``asf``).
        asf: the ASF skeleton of an AMC file.
        name_map: a built-in map name (``mixamo``, ``cmu``, ...), a JSON map file, a
            :class:`~bodymodel.formats.name_maps.NameMap`, or None to detect it from the names.
        fps: resample the result to this rate (Hz); None keeps the source's.
        body: the subject to retarget onto (the default body if None).
        max_frames: use only the first frames of the source.
        source_fps: the capture rate of an AMC file (Hz; default 120, CMU's).
        calibrate: align elbow and knee bending with our y axes (step 2b).

    Raises:
        InputError: for unreadable files or joint names no map knows.
    """
    skel = read_source(path, asf, source_fps)
    if max_frames is not None:
        skel = skel.first_frames(max_frames)
    nmap = get_map(name_map, skel, str(Path(path)))
    result = retarget(skel, nmap, body, calibrate=calibrate)
    if fps is not None:
        result = dataclasses.replace(result, motion=result.motion.resample(fps))
    return result
