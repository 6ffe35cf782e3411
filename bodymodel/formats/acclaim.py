"""Acclaim ASF/AMC (CMU mocap style) into a :class:`~bodymodel.formats.source_skeleton.SourceSkeleton`.

ASF gives the skeleton: ``:units`` (``mass``, ``length``, ``angle deg|rad``), ``:root``
(``order`` of the AMC root values, ``axis`` order, ``position``, ``orientation``),
``:bonedata`` (per bone: ``name``, ``direction`` in global coordinates at rest,
``length``, ``axis a b c ORDER``, ``dof``) and ``:hierarchy``. AMC gives, per frame, a
frame number then ``bone values...`` lines.

Transforms (the Acclaim convention): a bone's axis rotation ``C`` is the product of
rotations by the ``axis`` angles about the global axes in ``ORDER`` (extrinsic, so
``XYZ`` gives ``Rz Ry Rx``); its motion ``M`` is the same product of its dof angles in
dof order; its local transform is ``L = C M C^-1`` and its global rotation ``G = G_parent
L``. The bone runs from its parent's far end to that point plus ``G direction length``.
A bone becomes a joint of the source skeleton at its near end, whose frame is ``G C``
(rest ``C``); a bone without children gets an end site ``<bone>_end`` at its far end.

AMC has no frame rate: CMU's is 120 Hz, the default here. Lengths stay in the file's
unit; with CMU's ``length 0.45`` a unit is 1/0.45 inch (``metres_per_unit`` =
0.0254 / 0.45), recorded but not needed for retargeting.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel.errors import InputError
from bodymodel.fileio import require_file
from bodymodel.formats.source_skeleton import Y_UP_TO_Z_UP, SourceSkeleton, check_channel_values

CMU_FPS = 120.0


@dataclass
class Bone:
    """One ASF bone (the root has ``name == "root"`` and no direction)."""

    name: str
    direction: np.ndarray = field(default_factory=lambda: np.zeros(3))
    length: float = 0.0
    axis: np.ndarray = field(default_factory=lambda: np.zeros(3))
    axis_order: str = "XYZ"
    dof: list[str] = field(default_factory=list)
    children: list[str] = field(default_factory=list)
    parent: str | None = None


@dataclass
class Asf:
    """A parsed ASF skeleton.

    Attributes:
        bones: by name, ``root`` included.
        root_order: the AMC root value order, e.g. ``["tx", "ty", "tz", "rx", "ry", "rz"]``.
        root_position: (3,) rest position of the root.
        length_unit: the ``:units length`` value (file unit = 1/value inch, CMU).
        degrees: angles are in degrees.
    """

    bones: dict[str, Bone]
    root_order: list[str]
    root_position: np.ndarray
    length_unit: float = 1.0
    degrees: bool = True


def _floats(tokens: list[str], where: str) -> np.ndarray:
    try:
        values = np.array([float(t) for t in tokens])
    except ValueError:
        raise InputError(f"{where}: expected numbers, got {' '.join(tokens)!r}") from None
    if not np.isfinite(values).all():
        raise InputError(f"{where}: a value is not finite ({' '.join(tokens)!r})")
    return values


def parse_asf_text(text: str, where: str = "ASF") -> Asf:
    """Parse ASF text (see the module docstring)."""
    lines = [ln.split("#", 1)[0].strip() for ln in text.splitlines()]
    if not any(ln.lower().startswith(":bonedata") for ln in lines):
        raise InputError(f"{where} is not an ASF file (no :bonedata section)")
    bones: dict[str, Bone] = {"root": Bone("root")}
    root_order = ["tx", "ty", "tz", "rx", "ry", "rz"]
    root_pos = np.zeros(3)
    length_unit = 1.0
    degrees = True
    section = ""
    current: Bone | None = None
    for ln in lines:
        if not ln:
            continue
        tok = ln.split()
        key = tok[0].lower()
        if key.startswith(":"):
            section = key
            current = None
            if key in (":units", ":root", ":bonedata", ":hierarchy"):
                continue
            continue
        if section == ":units" and len(tok) >= 2:
            if key == "length":
                length_unit = float(_floats(tok[1:2], where)[0])
            elif key == "angle":
                degrees = tok[1].lower().startswith("deg")
        elif section == ":root":
            if key == "order":
                root_order = [t.lower() for t in tok[1:]]
            elif key == "axis":
                bones["root"].axis_order = tok[1].upper()
            elif key == "position":
                root_pos = _floats(tok[1:4], where)
            elif key == "orientation":
                bones["root"].axis = _floats(tok[1:4], where)
        elif section == ":bonedata":
            if key == "begin":
                current = Bone("")
            elif key == "end":
                if current is None or not current.name:
                    raise InputError(f"{where}: a bone without a name")
                bones[current.name] = current
                current = None
            elif current is not None:
                if key == "name":
                    current.name = tok[1]
                elif key == "direction":
                    current.direction = _floats(tok[1:4], where)
                elif key == "length":
                    current.length = float(_floats(tok[1:2], where)[0])
                elif key == "axis":
                    current.axis = _floats(tok[1:4], where)
                    current.axis_order = tok[4].upper() if len(tok) > 4 else "XYZ"
                elif key == "dof":
                    current.dof = [t.lower() for t in tok[1:]]
        elif section == ":hierarchy":
            if key in ("begin", "end"):
                continue
            parent = tok[0]
            if parent not in bones:
                raise InputError(f"{where}: :hierarchy names an unknown bone {parent!r}")
            for child in tok[1:]:
                if child not in bones:
                    raise InputError(f"{where}: :hierarchy names an unknown bone {child!r}")
                bones[parent].children.append(child)
                bones[child].parent = parent
    orphans = [n for n, b in bones.items() if n != "root" and b.parent is None]
    if orphans:
        raise InputError(f"{where}: bones outside the :hierarchy: {', '.join(orphans)}")
    return Asf(bones, root_order, root_pos, length_unit, degrees)


def parse_amc_text(text: str, asf: Asf, where: str = "AMC") -> dict[str, np.ndarray]:
    """Per-bone (T, n_dof) values of an AMC file, in the ASF's angle unit."""
    frames: list[dict[str, list[str]]] = []
    for ln in text.splitlines():
        s = ln.strip()
        if not s or s.startswith("#") or s.startswith(":"):
            continue
        tok = s.split()
        if len(tok) == 1 and tok[0].isdigit():
            frames.append({})
            continue
        if not frames:
            raise InputError(f"{where} is not an AMC file (data before the first frame number)")
        frames[-1][tok[0]] = tok[1:]
    if not frames:
        raise InputError(f"{where}: no frames (is it an AMC file?)")
    unknown = sorted({n for fr in frames for n in fr} - set(asf.bones))
    if unknown:
        raise InputError(f"{where}: bones not in the ASF: {', '.join(unknown)} (wrong --asf?)")
    first = set(frames[0])
    for f, fr in enumerate(frames):
        if set(fr) != first:
            missing = sorted(first - set(fr)) or sorted(set(fr) - first)
            raise InputError(
                f"{where}: frame {f} gives {len(fr)} bones, frame 0 gives {len(first)} "
                f"(differing: {', '.join(missing[:4])}); is the file cut short?"
            )
    out: dict[str, np.ndarray] = {}
    sizes = {n: (len(asf.root_order) if n == "root" else len(b.dof)) for n, b in asf.bones.items()}
    for name, k in sizes.items():
        if k == 0:
            continue
        vals = np.zeros((len(frames), k))
        for f, fr in enumerate(frames):
            tok = fr.get(name)
            if tok is None:
                continue  # a bone no frame gives keeps its rest pose
            if len(tok) != k:
                raise InputError(
                    f"{where}: frame {f} gives {len(tok)} values for {name!r}, expected {k}"
                )
            vals[f] = _floats(tok, where)
        check_channel_values(vals, f"{where} ({name})")
        out[name] = vals
    return out


def _axis_rotation(angles: np.ndarray, order: str, degrees: bool) -> np.ndarray:
    return Rotation.from_euler(order.lower(), angles, degrees=degrees).as_matrix()


def acclaim_skeleton(
    asf: Asf, values: dict[str, np.ndarray], fps: float = CMU_FPS
) -> SourceSkeleton:
    """The source skeleton of an ASF driven by AMC values (transforms in the module docstring)."""
    t = len(next(iter(values.values()))) if values else 1
    order = ["root"]
    for name in order:
        order.extend(asf.bones[name].children)

    joints = _Joints()
    far_end: dict[str, np.ndarray] = {}  # (T, 3) far end of each bone
    far_rest: dict[str, np.ndarray] = {}
    global_rot: dict[str, np.ndarray] = {}  # (T, 3, 3) G of each bone

    c_root, trans, g_root = _root_motion(asf, values.get("root"), t)
    global_rot["root"] = g_root
    far_end["root"] = trans
    far_rest["root"] = asf.root_position.astype(float)
    joints.add("root", -1, False, far_rest["root"], c_root, trans, g_root @ c_root)

    for name in order[1:]:
        b = asf.bones[name]
        c = _axis_rotation(b.axis, b.axis_order, asf.degrees)
        if b.dof:
            v = values.get(name, np.zeros((t, len(b.dof))))
            m = Rotation.from_euler("".join(d[1] for d in b.dof if d.startswith("r")),
                                    v[:, [k for k, d in enumerate(b.dof) if d.startswith("r")]],
                                    degrees=asf.degrees).as_matrix()  # fmt: skip
            g = global_rot[b.parent] @ (c @ m @ c.T)
        else:
            g = np.array(global_rot[b.parent])
        global_rot[name] = g
        vec = b.direction / max(np.linalg.norm(b.direction), 1e-12) * b.length
        near = far_end[b.parent]
        near_rest = far_rest[b.parent]
        far_end[name] = near + np.einsum("tij,j->ti", g, vec)
        far_rest[name] = near_rest + vec
        joints.add(name, joints.index[b.parent], False, near_rest, c, near, g @ c)
        if not b.children:
            end = f"{name}_end"
            joints.add(end, joints.index[name], True, far_rest[name], c, far_end[name], g @ c)
    return joints.skeleton(asf, fps)


def _root_motion(
    asf: Asf, rv: np.ndarray | None, t: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The root's axis rotation C (3, 3), its position (T, 3) and its global rotation
    G = C M C^T (T, 3, 3), from its AMC values (T, channels) in ``asf.root_order``."""
    root = asf.bones["root"]
    c_root = _axis_rotation(root.axis, root.axis_order, asf.degrees)
    if rv is None:
        rv = np.zeros((t, len(asf.root_order)))
    trans = np.broadcast_to(asf.root_position, (t, 3)).copy()
    rot_seq, rot_cols = "", []
    for k, ch in enumerate(asf.root_order):
        if ch.startswith("t"):
            trans[:, "xyz".index(ch[1])] = rv[:, k]
        else:
            rot_seq += ch[1]
            rot_cols.append(k)
    m_root = (
        Rotation.from_euler(rot_seq, rv[:, rot_cols], degrees=asf.degrees).as_matrix()
        if rot_seq
        else np.broadcast_to(np.eye(3), (t, 3, 3))
    )
    return c_root, trans, c_root @ m_root @ c_root.T


@dataclass
class _Joints:
    """The joints of the skeleton being built, in order (ASF axes)."""

    names: list[str] = field(default_factory=list)
    parents: list[int] = field(default_factory=list)
    is_end: list[bool] = field(default_factory=list)
    rest_pos: list[np.ndarray] = field(default_factory=list)
    rest_rot: list[np.ndarray] = field(default_factory=list)
    pos: list[np.ndarray] = field(default_factory=list)
    rot: list[np.ndarray] = field(default_factory=list)
    index: dict[str, int] = field(default_factory=dict)

    def add(self, name: str, parent: int, end: bool, rp, rr, p, r) -> None:
        self.index[name] = len(self.names)
        self.names.append(name)
        self.parents.append(parent)
        self.is_end.append(end)
        self.rest_pos.append(rp)
        self.rest_rot.append(rr)
        self.pos.append(p)
        self.rot.append(r)

    def skeleton(self, asf: Asf, fps: float) -> SourceSkeleton:
        """The joints as a :class:`SourceSkeleton`, turned from the ASF's y up to z up."""
        a = Y_UP_TO_Z_UP
        rest_pos_a = np.array(self.rest_pos)
        parents = self.parents
        offsets = rest_pos_a - np.where(
            np.array(parents)[:, None] >= 0, rest_pos_a[np.maximum(parents, 0)], 0.0
        )
        mpu = 0.0254 / asf.length_unit
        return SourceSkeleton(
            names=tuple(self.names),
            parents=tuple(parents),
            offsets=offsets @ a.T,
            rest_pos=rest_pos_a @ a.T,
            rest_rot=a @ np.array(self.rest_rot) @ a.T,
            pos=np.stack(self.pos, axis=1) @ a.T,
            rot=a @ np.stack(self.rot, axis=1) @ a.T,
            fps=fps,
            is_end=tuple(self.is_end),
            unit=f"1/{asf.length_unit:g} inch",
            metres_per_unit=mpu,
            source_format="asf/amc",
        )


def read_asf(path: str | os.PathLike) -> Asf:
    """Read an ASF file."""
    p = require_file(path)
    try:
        return parse_asf_text(p.read_text(errors="replace"), str(p))
    except (IndexError, KeyError, ValueError) as exc:  # a damaged section
        raise InputError(f"{p}: not a valid ASF file ({type(exc).__name__}: {exc})") from None


def read_acclaim(
    amc: str | os.PathLike, asf: str | os.PathLike, fps: float = CMU_FPS
) -> SourceSkeleton:
    """Read an AMC motion with its ASF skeleton.

    Args:
        amc: the motion file.
        asf: the skeleton file.
        fps: the capture rate (AMC does not store it; CMU's is 120 Hz).
    """
    skel = read_asf(asf)
    p = require_file(amc)
    values = parse_amc_text(p.read_text(errors="replace"), skel, str(p))
    try:
        return acclaim_skeleton(skel, values, fps)
    except (IndexError, KeyError, ValueError) as exc:
        raise InputError(f"{asf}: its skeleton cannot drive {p} ({type(exc).__name__}: "
                         f"{exc})") from None  # fmt: skip
