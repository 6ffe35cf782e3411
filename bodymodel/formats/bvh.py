"""BVH: read any BVH into a :class:`~bodymodel.formats.source_skeleton.SourceSkeleton`, write ours.

Reading accepts any channel order per joint (3 rotation channels, 6 with position, or
any subset), ``End Site`` blocks, CRLF line ends and tabs. A joint's local rotation is
the product of its rotation channels in the order listed (intrinsic: ``Zrotation
Xrotation Yrotation`` is ``Rz Rx Ry``); its local translation is its ``OFFSET`` plus its
position channels. The file is taken to be Y up and converted to our Z-up world with
:data:`~bodymodel.formats.source_skeleton.Y_UP_TO_Z_UP`; the retargeter finds which way the
skeleton faces.

Writing (:func:`save_bvh`) produces a file Blender's importer reads with its defaults:

- units: metres (import with Scale 1); up axis: +Y; the body faces +Z at rest with its
  left along +X (the CMU/Mixamo convention: our (x, y, z) is written as BVH (y, z, x)).
  Blender's importer defaults (Forward -Z, Up Y) map BVH +Z to Blender -Y, so the
  character stands on Blender's floor facing -Y, towards the front view (not checked in
  Blender itself here; an independent parser, bvhio, is the test's reference).
- hierarchy: our 11 links as joints, named as in :data:`bodymodel.skeleton.LINK_NAMES`
  (``pelvis`` is the root), each at its joint centre with the offsets of our geometry;
  End Sites at the top of the head, the wrists and the ankles.
- channels: root ``Xposition Yposition Zposition Zrotation Xrotation Yrotation``,
  every other joint ``Zrotation Xrotation Yrotation``, degrees. Zero angles are our
  rest pose (standing, arms down). Our hinges ``R = Rx(a) Ry(b) Rz(c)`` in our axes,
  re-expressed in the BVH axes and decomposed in this channel order, give exactly the
  channel values ``(a, b, c)`` (BVH z, x, y are our x, y, z; :func:`zxy_channels_deg`),
  so the file holds exactly our link rotations with continuous curves.
"""

from __future__ import annotations

import io
import os
import re
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel.anthropometry import Geometry
from bodymodel.body import get_body
from bodymodel.errors import InputError
from bodymodel.fileio import require_file, write_text
from bodymodel.formats.source_skeleton import (
    Y_UP_TO_Z_UP,
    SourceSkeleton,
    check_channel_values,
    guess_unit,
)
from bodymodel.limits import FPS_MOTION
from bodymodel.motion import Motion
from bodymodel.rotations import euler_xyz
from bodymodel.skeleton import HINGE_QPOS, LINK_NAMES, LINKS, ROOT_POS, ROOT_QUAT

_CHANNELS = {
    "xposition": ("p", 0),
    "yposition": ("p", 1),
    "zposition": ("p", 2),
    "xrotation": ("r", 0),
    "yrotation": ("r", 1),
    "zrotation": ("r", 2),
}
# our (x, y, z) -> BVH (y, z, x): the inverse of the import conversion
_OURS_TO_BVH = Y_UP_TO_Z_UP.T
EXPORT_ROOT_CHANNELS = (
    "Xposition",
    "Yposition",
    "Zposition",
    "Zrotation",
    "Xrotation",
    "Yrotation",
)
EXPORT_JOINT_CHANNELS = ("Zrotation", "Xrotation", "Yrotation")
END_SITE_SUFFIX = "_end"


@dataclass
class _Joint:
    name: str
    parent: int
    offset: np.ndarray
    channels: list[str]
    is_end: bool


def _tokens(text: str) -> list[str]:
    return text.replace("{", " { ").replace("}", " } ").split()


def _parse_hierarchy(tokens: list[str], where: str) -> list[_Joint]:
    """The joints of a HIERARCHY block's tokens, End Sites included, parents first.

    Raises:
        InputError: for any malformed part, naming it.
    """
    return _Hierarchy(tokens, where).parse()


class _Hierarchy:
    """A reader of HIERARCHY tokens: one method per keyword, each advancing ``i``."""

    def __init__(self, tokens: list[str], where: str) -> None:
        self.tokens, self.where = tokens, where
        self.i, self.n = 0, len(tokens)
        self.joints: list[_Joint] = []
        self.stack: list[int] = []  # the open joints, innermost last
        self.pending: int | None = None  # the joint whose '{' is expected next

    def parse(self) -> list[_Joint]:
        tokens, where = self.tokens, self.where
        while self.i < self.n:
            tok = tokens[self.i]
            low = tok.lower()
            if low in ("root", "joint") or (
                low == "end" and self.i + 1 < self.n and tokens[self.i + 1].lower() == "site"
            ):
                self._joint(low)
            elif tok == "{":
                if self.pending is None:
                    raise InputError(f"{where}: unexpected '{{'")
                self.stack.append(self.pending)
                self.pending = None
                self.i += 1
            elif tok == "}":
                if not self.stack:
                    raise InputError(f"{where}: unbalanced '}}' in HIERARCHY")
                self.stack.pop()
                self.i += 1
            elif low == "offset":
                if not self.stack:
                    raise InputError(f"{where}: OFFSET outside a joint")
                self.i += 1
                self.joints[self.stack[-1]].offset = self._floats(3)
                self.i += 3
            elif low == "channels":
                self._channels()
            else:
                raise InputError(f"{where}: unexpected {tok!r} in HIERARCHY")
        if self.stack or self.pending is not None:
            raise InputError(f"{where}: the HIERARCHY block is not closed")
        if not self.joints:
            raise InputError(f"{where}: no ROOT in HIERARCHY")
        return self.joints

    def _need(self, k: int) -> None:
        if self.i + k > self.n:
            raise InputError(f"{self.where}: the HIERARCHY block ends early")

    def _floats(self, k: int) -> np.ndarray:
        self._need(k)
        values = self.tokens[self.i : self.i + k]
        try:
            return np.array([float(v) for v in values])
        except ValueError:
            raise InputError(
                f"{self.where}: expected {k} numbers, got {' '.join(values)!r}"
            ) from None

    def _joint(self, low: str) -> None:
        """ROOT name, JOINT name or End Site: a new joint whose '{' comes next."""
        where = self.where
        parent = self.stack[-1] if self.stack else -1
        is_end = low == "end"
        if is_end:
            self.i += 2
            if parent < 0:
                raise InputError(f"{where}: an End Site outside any joint")
            name = self.joints[parent].name + END_SITE_SUFFIX
        else:
            self._need(2)
            name = self.tokens[self.i + 1]
            self.i += 2
            if low == "root" and self.joints:
                raise InputError(
                    f"{where}: more than one ROOT (only one skeleton per file is read)"
                )
            if low == "joint" and parent < 0:
                raise InputError(f"{where}: JOINT {name!r} outside the ROOT")
        self.joints.append(_Joint(name, parent, np.zeros(3), [], is_end))
        self.pending = len(self.joints) - 1

    def _channels(self) -> None:
        """CHANNELS k name ...: the open joint's channels, lower case."""
        where, tokens = self.where, self.tokens
        if not self.stack:
            raise InputError(f"{where}: CHANNELS outside a joint")
        self._need(2)
        try:
            k = int(tokens[self.i + 1])
        except ValueError:
            raise InputError(
                f"{where}: CHANNELS needs a count, got {tokens[self.i + 1]!r}"
            ) from None
        self.i += 2
        self._need(k)
        chans = tokens[self.i : self.i + k]
        joint = self.joints[self.stack[-1]]
        for c in chans:
            if c.lower() not in _CHANNELS:
                raise InputError(f"{where}: unknown channel {c!r} of joint {joint.name!r}")
        joint.channels = [c.lower() for c in chans]
        self.i += k


def _parse_motion(lines: list[str], n_channels: int, where: str) -> tuple[np.ndarray, float]:
    head: dict[str, str] = {}
    k = 0
    while k < len(lines) and len(head) < 2:
        line = lines[k].strip()
        k += 1
        if not line:
            continue
        m = re.match(r"(frames|frame\s+time)\s*:\s*(\S+)\s*$", line, re.IGNORECASE)
        if not m:
            raise InputError(
                f"{where}: expected 'Frames:' and 'Frame Time:' after MOTION, got {line[:40]!r}"
            )
        head[" ".join(m.group(1).lower().split())] = m.group(2)
    if "frames" not in head or "frame time" not in head:
        raise InputError(f"{where}: the MOTION block lacks 'Frames:' or 'Frame Time:'")
    try:
        n_frames = int(head["frames"])
        dt = float(head["frame time"])
    except ValueError:
        raise InputError(f"{where}: bad 'Frames:' or 'Frame Time:' value") from None
    if n_frames < 1:
        raise InputError(f"{where}: the file has no frames (Frames: {n_frames})")
    lo, hi = 1.0 / FPS_MOTION[1], 1.0 / FPS_MOTION[0]
    if not (np.isfinite(dt) and lo <= dt <= hi):
        raise InputError(f"{where}: 'Frame Time:' must be {lo:g} to {hi:g} s, got {dt:g}")
    rows = [ln for ln in lines[k:] if ln.strip()]
    if len(rows) < n_frames:
        raise InputError(
            f"{where}: truncated MOTION block: the header says {n_frames} frames, the file has {len(rows)}"
        )
    rows = rows[:n_frames]
    counts = np.array([len(r.split()) for r in rows])
    bad = np.flatnonzero(counts != n_channels)
    if len(bad):
        f = int(bad[0])
        raise InputError(
            f"{where}: frame {f} has {counts[f]} values, the HIERARCHY has {n_channels} channels"
        )
    try:
        values = np.array(" ".join(rows).split(), dtype=np.float64).reshape(n_frames, n_channels)
    except ValueError:
        raise InputError(f"{where}: a frame holds a value that is not a number") from None
    if not np.isfinite(values).all():
        f = int(np.argwhere(~np.isfinite(values))[0, 0])
        raise InputError(f"{where}: frame {f} holds a non-finite value")
    check_channel_values(values, where)
    fps = 1.0 / dt
    # "Frame Time: 0.033332" means 30 Hz written with few digits, not 30.0012 Hz
    if abs(fps - round(fps)) < 1e-4 * fps:
        fps = float(round(fps))
    return values, fps


def _local_rotations(chans: list[str], values: np.ndarray) -> np.ndarray:
    """(T, 3, 3) product of a joint's rotation channels in the listed order."""
    rot = [(c, values[:, i]) for i, c in enumerate(chans) if _CHANNELS[c][0] == "r"]
    t = values.shape[0]
    if not rot:
        return np.broadcast_to(np.eye(3), (t, 3, 3)).copy()
    seq = "".join("XYZ"[_CHANNELS[c][1]] for c, _ in rot)
    angles = np.column_stack([v for _, v in rot])
    return Rotation.from_euler(seq, angles, degrees=True).as_matrix().reshape(t, 3, 3)


def parse_bvh_text(text: str, where: str = "BVH") -> SourceSkeleton:
    """Parse BVH text into a source skeleton in our Z-up world (see module docstring).

    Raises:
        InputError: for text that is not BVH, a truncated MOTION block, or a frame with
            the wrong count of values.
    """
    text = text.lstrip("\ufeff")
    stripped = text.lstrip()
    if not stripped.upper().startswith("HIERARCHY"):
        raise InputError(f"{where} is not a BVH file (it does not start with HIERARCHY)")
    m = re.search(r"^\s*MOTION\s*$", text, re.MULTILINE)
    if m is None:
        raise InputError(f"{where}: no MOTION block (truncated BVH?)")
    hier = text[text.upper().index("HIERARCHY") + len("HIERARCHY") : m.start()]
    joints = _parse_hierarchy(_tokens(hier), where)
    n_channels = sum(len(j.channels) for j in joints)
    values, fps = _parse_motion(text[m.end() :].splitlines(), n_channels, where)

    t = values.shape[0]
    n_j = len(joints)
    rot = np.empty((t, n_j, 3, 3))
    pos = np.empty((t, n_j, 3))
    rest_pos = np.empty((n_j, 3))
    col = 0
    for i, j in enumerate(joints):
        v = values[:, col : col + len(j.channels)]
        col += len(j.channels)
        local_r = _local_rotations(j.channels, v)
        trans = np.broadcast_to(j.offset, (t, 3)).copy()
        for k, c in enumerate(j.channels):
            kind, axis = _CHANNELS[c]
            if kind == "p":
                trans[:, axis] += v[:, k]
        if j.parent < 0:
            rot[:, i] = local_r
            pos[:, i] = trans
            rest_pos[i] = j.offset
        else:
            rot[:, i] = rot[:, j.parent] @ local_r
            pos[:, i] = pos[:, j.parent] + np.einsum("tij,tj->ti", rot[:, j.parent], trans)
            rest_pos[i] = rest_pos[j.parent] + j.offset

    a = Y_UP_TO_Z_UP
    names = tuple(j.name for j in joints)
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InputError(f"{where}: joint names occur twice: {', '.join(dup)}")
    # the hip-to-foot extent of the rest pose tells the unit; the tallest chain is a proxy
    height = float(np.ptp(rest_pos[:, 1])) / 2.0
    unit, mpu = guess_unit(height)
    return SourceSkeleton(
        names=names,
        parents=tuple(j.parent for j in joints),
        offsets=np.array([j.offset for j in joints]) @ a.T,
        rest_pos=rest_pos @ a.T,
        rest_rot=np.broadcast_to(np.eye(3), (n_j, 3, 3)),
        pos=pos @ a.T,
        rot=a @ rot @ a.T,
        fps=fps,
        is_end=tuple(j.is_end for j in joints),
        unit=unit,
        metres_per_unit=mpu,
        source_format="bvh",
    )


def read_bvh(path: str | os.PathLike) -> SourceSkeleton:
    """Read a BVH file (see :func:`parse_bvh_text`)."""
    p = require_file(path)
    raw = p.read_bytes()
    if b"\x00" in raw[:4096]:
        raise InputError(f"{p} is not a BVH file (binary content)")
    return parse_bvh_text(raw.decode("utf-8", errors="replace"), str(p))


# --- writing ---------------------------------------------------------------------------


def _end_sites(g: Geometry) -> dict[str, np.ndarray]:
    return {
        "head": np.array([0.0, 0.0, g.head]),
        "forearm_l": np.array([0.0, 0.0, -g.forearm]),
        "forearm_r": np.array([0.0, 0.0, -g.forearm]),
        "shank_l": np.array([0.0, 0.0, -g.shank]),
        "shank_r": np.array([0.0, 0.0, -g.shank]),
    }


def zxy_channels_deg(hinges: np.ndarray) -> np.ndarray:
    """(T, 3) BVH ``Zrotation Xrotation Yrotation`` values (deg) of our hinge angles.

    Re-expressed in the BVH axes, ``P Rx(a) Ry(b) Rz(c) P^T`` (``P`` our axes -> BVH) is
    ``Rz(a) Rx(b) Ry(c)``, because BVH's z, x, y axes are our x, y, z: the ZXY
    decomposition in the BVH frame gives back exactly ``(a, b, c)``. Writing those
    numbers (rather than a fresh decomposition, whose principal branch jumps once a
    knee bends past 90 deg) keeps the curves continuous.

    Args:
        hinges: (T, 3) our ``_x, _y, _z`` angles of one joint (rad).
    """
    return np.rad2deg(np.asarray(hinges, dtype=np.float64))


def bvh_text(motion: Motion) -> str:
    """The BVH text of a motion (format in the module docstring)."""
    body = get_body(motion.body)
    model = body.model
    p = _OURS_TO_BVH
    ends = _end_sites(body.geometry)
    children: dict[str, list[str]] = {n: [] for n in LINK_NAMES}
    for link in LINKS[1:]:
        children[link.parent].append(link.name)

    out = io.StringIO()
    out.write("HIERARCHY\n")

    def fmt(v: np.ndarray) -> str:
        return " ".join(f"{x:.12f}" for x in v)

    def write_joint(name: str, depth: int) -> None:
        ind = "\t" * depth
        if name == "pelvis":
            out.write(f"ROOT {name}\n{ind}{{\n")
            out.write(f"{ind}\tOFFSET {fmt(np.zeros(3))}\n")
            out.write(f"{ind}\tCHANNELS 6 {' '.join(EXPORT_ROOT_CHANNELS)}\n")
        else:
            bid = body.link_ids[name]
            out.write(f"{ind}JOINT {name}\n{ind}{{\n")
            out.write(f"{ind}\tOFFSET {fmt(p @ model.body_pos[bid])}\n")
            out.write(f"{ind}\tCHANNELS 3 {' '.join(EXPORT_JOINT_CHANNELS)}\n")
        for child in children[name]:
            write_joint(child, depth + 1)
        if name in ends:
            out.write(
                f"{ind}\tEnd Site\n{ind}\t{{\n{ind}\t\tOFFSET {fmt(p @ ends[name])}\n{ind}\t}}\n"
            )
        out.write(f"{ind}}}\n")

    write_joint("pelvis", 0)
    q = motion.qpos
    t = motion.n_frames
    columns = [q[:, ROOT_POS] @ p.T]
    root = Rotation.from_quat(q[:, ROOT_QUAT], scalar_first=True).as_matrix()
    # the pelvis in our axes as x-y-z angles, continuous over time: the same identity
    columns.append(zxy_channels_deg(euler_xyz(root, np.zeros(3))))
    # the BVH joint order (depth first through ``children``) is LINKS order
    for k in range(len(LINKS) - 1):
        columns.append(zxy_channels_deg(q[:, HINGE_QPOS + 3 * k : HINGE_QPOS + 3 * k + 3]))
    table = np.column_stack(columns)
    out.write(f"MOTION\nFrames: {t}\nFrame Time: {1.0 / motion.fps:.10f}\n")
    np.savetxt(out, table, fmt="%.10f", delimiter=" ")
    return out.getvalue()


def save_bvh(path: str | os.PathLike, motion: Motion) -> None:
    """Write a motion as BVH (metres, Y up, facing +Z; see the module docstring)."""
    write_text(path, bvh_text(motion))
