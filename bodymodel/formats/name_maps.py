"""Name maps: which joints of a mocap skeleton drive which of our 11 segments.

For each of our links (:data:`bodymodel.skeleton.LINK_NAMES`) a map names three joints
of the source skeleton:

- ``proximal``: the joint at the segment's near end (the hip for a thigh);
- ``distal``: the joint or end site at its far end (the knee for a thigh); End Sites
  are named ``<parent>_end`` (``LeftForeArm_end``);
- ``twist``: the bone whose rotation gives the segment's twist about its length
  (usually the proximal joint; for a torso made of several spine bones, the chest).

The ``pelvis`` entry is special: ``proximal`` and ``distal`` are the right and the left
hip joints (the hip line), and ``twist`` is the hips (root) bone. Each name may be a list
of alternatives: the first one present in the file wins.

Built-in maps (:data:`BUILTIN_MAPS`, read from ``name_maps.json`` beside this module,
tried in this order when detecting): ``hitogata``
(our own BVH export), ``mixamo`` (``mixamorig:`` names), ``mocapbank`` (Hips, Chest,
Chest2, LeftShoulder = upper arm, LeftElbow, LeftWrist, LeftHip, LeftKnee, LeftAnkle),
``cmu`` (Acclaim ASF: root, lfemur, ltibia, lfoot, lowerback, thorax, lowerneck, head,
lhumerus, lradius, lwrist) and ``plain`` (Hips, Spine, Neck, LeftUpLeg, LeftLeg,
LeftFoot, LeftArm, LeftForeArm, as in DeepMimic files). With ``strip_prefix`` (the
default) any ``xxx:`` namespace before a name is ignored, so ``mixamorig:Hips`` and
``Armature:Hips`` both match ``Hips``.

A user map is a JSON file (``hitogata import --map MAP.json``), for example
``examples/name_map_example.json``::

    {
      "name": "my_rig",
      "strip_prefix": true,
      "segments": {
        "pelvis":      {"proximal": "R_Hip", "distal": "L_Hip", "twist": "Pelvis"},
        "torso":       {"proximal": "Spine1", "distal": "Neck", "twist": ["Chest", "Spine1"]},
        "head":        {"proximal": "Neck", "distal": "Head_end", "twist": "Head"},
        "upper_arm_l": {"proximal": "L_Shoulder", "distal": "L_Elbow"},
        "forearm_l":   {"proximal": "L_Elbow", "distal": "L_Wrist"},
        "thigh_l":     {"proximal": "L_Hip", "distal": "L_Knee"},
        "shank_l":     {"proximal": "L_Knee", "distal": "L_Ankle"},
        "...":         "and the same for upper_arm_r, forearm_r, thigh_r, shank_r"
      }
    }

All 11 segments are required; ``twist`` defaults to ``proximal``. ``native`` (optional,
default false) says that the source is our own body (our BVH export: metres, floor at
height 0, our hinge axes), so the importer keeps the root height instead of putting the
lowest ankle on the floor, and does not re-align elbow and knee axes.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from bodymodel.errors import InputError
from bodymodel.fileio import load_json
from bodymodel.formats.source_skeleton import SourceSkeleton
from bodymodel.skeleton import LINK_NAMES

ROLES = ("proximal", "distal", "twist")


@dataclass(frozen=True)
class SegmentRoles:
    """Source joint names (alternatives, first present wins) for one of our segments."""

    proximal: tuple[str, ...]
    distal: tuple[str, ...]
    twist: tuple[str, ...]


@dataclass(frozen=True)
class NameMap:
    """A name map (see the module docstring).

    Attributes:
        name: what to call it in messages.
        segments: our link name -> its source joints.
        strip_prefix: ignore ``xxx:`` namespaces in the file's names.
        native: the source is our own body (keep root height and hinge axes).
    """

    name: str
    segments: dict[str, SegmentRoles]
    strip_prefix: bool = True
    native: bool = False

    def __post_init__(self) -> None:
        missing = [n for n in LINK_NAMES if n not in self.segments]
        if missing:
            raise InputError(f"name map {self.name!r} lacks the segments {', '.join(missing)}")
        unknown = sorted(set(self.segments) - set(LINK_NAMES))
        if unknown:
            raise InputError(
                f"name map {self.name!r} names unknown segments {', '.join(unknown)}; "
                f"valid: {', '.join(LINK_NAMES)}"
            )

    def expected_names(self) -> list[str]:
        """Every source name the map can use, in segment order, without repeats."""
        out: list[str] = []
        for link in LINK_NAMES:
            for role in ROLES:
                for n in getattr(self.segments[link], role):
                    if n not in out:
                        out.append(n)
        return out

    def resolve(
        self, skeleton: SourceSkeleton
    ) -> tuple[dict[str, tuple[int, int, int]], list[str]]:
        """Joint indices of each segment's roles in ``skeleton``.

        Returns:
            ``(found, missing)``: link name -> (proximal, distal, twist) indices for the
            segments fully found, and a description of each role no alternative matched.
        """
        lookup: dict[str, int] = {}
        for i, n in enumerate(skeleton.names):
            lookup.setdefault(n, i)
        if self.strip_prefix:
            for i, n in enumerate(skeleton.names):
                lookup.setdefault(_strip(n), i)
        found: dict[str, tuple[int, int, int]] = {}
        missing: list[str] = []
        for link in LINK_NAMES:
            idx = []
            for role in ROLES:
                alts = getattr(self.segments[link], role)
                hit = next((lookup[a] for a in alts if a in lookup), None)
                if hit is None:
                    missing.append(f"{link}.{role} ({' or '.join(alts)})")
                idx.append(hit)
            if all(i is not None for i in idx):
                found[link] = (idx[0], idx[1], idx[2])
        return found, missing


def _strip(name: str) -> str:
    return name.rsplit(":", 1)[-1]


def _alts(value: object, where: str) -> tuple[str, ...]:
    if isinstance(value, str):
        return (value,)
    if isinstance(value, list) and value and all(isinstance(v, str) for v in value):
        return tuple(value)
    raise InputError(f"{where}: expected a joint name or a list of names, got {value!r}")


def map_from_dict(data: dict, where: str = "name map") -> NameMap:
    """A :class:`NameMap` from the JSON structure of the module docstring."""
    if not isinstance(data, dict) or not isinstance(data.get("segments"), dict):
        raise InputError(f"{where}: a name map is a JSON object with a 'segments' object")
    segments: dict[str, SegmentRoles] = {}
    for link, roles in data["segments"].items():
        if link == "...":
            continue
        if not isinstance(roles, dict) or "proximal" not in roles or "distal" not in roles:
            raise InputError(f"{where}: segment {link!r} needs 'proximal' and 'distal' names")
        prox = _alts(roles["proximal"], f"{where}: {link}.proximal")
        dist = _alts(roles["distal"], f"{where}: {link}.distal")
        twist = _alts(roles["twist"], f"{where}: {link}.twist") if "twist" in roles else prox
        segments[link] = SegmentRoles(prox, dist, twist)
    try:
        return NameMap(
            name=str(data.get("name", where)),
            segments=segments,
            strip_prefix=bool(data.get("strip_prefix", True)),
            native=bool(data.get("native", False)),
        )
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def load_name_map(path: str | os.PathLike) -> NameMap:
    """Read a JSON name map (format in the module docstring)."""
    p = Path(path)
    data = load_json(p)
    return map_from_dict(data, str(p))


BUILTIN_FILE = Path(__file__).with_name("name_maps.json")
"""The built-in maps as data: ``{"format": "hitogata-name-maps", "version": 1, "maps":
[...]}``, each map in the user map format above, in the order :func:`detect_map` tries
them."""


def _builtin_maps() -> dict[str, NameMap]:
    doc = load_json(BUILTIN_FILE)
    if not isinstance(doc, dict) or doc.get("format") != "hitogata-name-maps":
        raise InputError(f"{BUILTIN_FILE}: not a hitogata-name-maps file")
    maps = [map_from_dict(m, f"{BUILTIN_FILE} map {i}") for i, m in enumerate(doc["maps"])]
    return {m.name: m for m in maps}


BUILTIN_MAPS: dict[str, NameMap] = _builtin_maps()
"""The built-in maps by name, in the order :func:`detect_map` tries them."""
HITOGATA = BUILTIN_MAPS["hitogata"]
MIXAMO = BUILTIN_MAPS["mixamo"]
MOCAPBANK = BUILTIN_MAPS["mocapbank"]
CMU = BUILTIN_MAPS["cmu"]
PLAIN = BUILTIN_MAPS["plain"]


def detect_map(skeleton: SourceSkeleton, where: str = "the file") -> NameMap:
    """The first built-in map whose names the skeleton holds.

    Raises:
        InputError: listing the names each map expected and how to give a map.
    """
    reports = []
    closest: tuple[int, str, list[str]] | None = None
    for m in BUILTIN_MAPS.values():
        _, missing = m.resolve(skeleton)
        if not missing:
            return m
        reports.append(f"{m.name}: {', '.join(m.expected_names())}")
        if closest is None or len(missing) < closest[0]:
            closest = (len(missing), m.name, missing)
    assert closest is not None
    shown = ", ".join(skeleton.names[:12]) + (", ..." if len(skeleton.names) > 12 else "")
    raise InputError(
        f"{where}: no built-in name map knows its joints ({shown}); the closest, "
        f"{closest[1]}, lacks {'; '.join(closest[2])}. The maps expect: "
        + "; ".join(reports)
        + ". Write a JSON map (see examples/name_map_example.json) and pass --map MAP.json"
    )


def get_map(
    spec: str | os.PathLike | NameMap | None, skeleton: SourceSkeleton, where: str
) -> NameMap:
    """The map to use: a :class:`NameMap`, a built-in name, a JSON path, or detection."""
    if spec is None:
        return detect_map(skeleton, where)
    if isinstance(spec, NameMap):
        return spec
    if str(spec) in BUILTIN_MAPS:
        return BUILTIN_MAPS[str(spec)]
    return load_name_map(spec)
