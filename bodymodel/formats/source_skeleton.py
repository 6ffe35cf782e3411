"""The common form of an imported mocap skeleton, whatever file it came from.

A :class:`SourceSkeleton` holds the joints of a BVH or ASF/AMC skeleton with their rest
pose and, per frame, every joint's global rotation and position, already converted to
our world: Z up. Mocap files are usually Y up; the conversion :data:`Y_UP_TO_Z_UP` maps
a source vector (x, y, z) to ours (z, x, y), so that a source facing +Z with its left
along +X (the CMU and Mixamo convention) faces our +x with its left along +y. A source
that faces another way at rest is turned about the vertical by the retargeter
(:mod:`bodymodel.formats.retarget`), which finds the facing from the hip line and the spine.

Rotations are conjugated by the conversion (``A G A^T``), so a joint whose frame is the
world's at rest keeps the identity as its rest rotation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bodymodel.arrays import readonly
from bodymodel.errors import InputError

Y_UP_TO_Z_UP = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
"""(3, 3) proper rotation taking source (x, y, z) (Y up, Z forward) to ours (z, x, y)."""


@dataclass(frozen=True)
class SourceSkeleton:
    """A mocap skeleton and its motion, in our Z-up world, in the source's length unit.

    Attributes:
        names: J joint names as in the file (end sites are ``<parent>_end``).
        parents: J indices of each joint's parent, -1 for the root; parents come first.
        offsets: (J, 3) rest offset of each joint from its parent, Z-up world axes.
        rest_pos: (J, 3) global rest positions (source unit).
        rest_rot: (J, 3, 3) global rest rotations (columns: the joint's axes in world).
        pos: (T, J, 3) global positions per frame (source unit).
        rot: (T, J, 3, 3) global rotations per frame.
        fps: frame rate (Hz).
        is_end: J booleans, True for end sites (no channels of their own).
        unit: the source's length unit as read or guessed (``"m"``, ``"cm"``, ...).
        metres_per_unit: that unit in metres, ``nan`` when unknown (retargeting does
            not need it: lengths cancel in the leg-length ratio).
        source_format: ``"bvh"`` or ``"asf/amc"``.
    """

    names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray = field(repr=False)
    rest_pos: np.ndarray = field(repr=False)
    rest_rot: np.ndarray = field(repr=False)
    pos: np.ndarray = field(repr=False)
    rot: np.ndarray = field(repr=False)
    fps: float
    is_end: tuple[bool, ...] = field(repr=False)
    unit: str = "unknown"
    metres_per_unit: float = float("nan")
    source_format: str = "bvh"

    def __post_init__(self) -> None:
        j = len(self.names)
        if len(self.parents) != j or len(self.is_end) != j:
            raise InputError("source skeleton: names, parents and is_end differ in length")
        for i, p in enumerate(self.parents):
            if not -1 <= p < i:
                raise InputError(
                    f"source skeleton: joint {self.names[i]!r} comes before its parent"
                )
        t = np.asarray(self.pos).shape[0]
        shapes = {
            "offsets": (j, 3),
            "rest_pos": (j, 3),
            "rest_rot": (j, 3, 3),
            "pos": (t, j, 3),
            "rot": (t, j, 3, 3),
        }
        for name, shape in shapes.items():
            a = np.asarray(getattr(self, name))
            if a.shape != shape:
                raise InputError(f"source skeleton: {name} has shape {a.shape}, expected {shape}")
            object.__setattr__(self, name, readonly(a))
        if t < 1:
            raise InputError("source skeleton: the motion has no frames")
        if not all(np.isfinite(getattr(self, n)).all() for n in shapes):
            raise InputError("source skeleton: a non-finite value in the motion")
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise InputError(f"source skeleton: frame rate must be positive, got {self.fps}")
        object.__setattr__(self, "fps", float(self.fps))

    @property
    def n_frames(self) -> int:
        return int(self.pos.shape[0])

    def index(self, name: str) -> int:
        """Index of a joint by its exact name."""
        return self.names.index(name)

    def first_frames(self, n: int) -> SourceSkeleton:
        """The skeleton with only its first ``n`` frames (all of them if fewer)."""
        if n < 1:
            raise InputError(f"frame count must be at least 1, got {n}")
        return SourceSkeleton(
            names=self.names,
            parents=self.parents,
            offsets=self.offsets,
            rest_pos=self.rest_pos,
            rest_rot=self.rest_rot,
            pos=self.pos[:n],
            rot=self.rot[:n],
            fps=self.fps,
            is_end=self.is_end,
            unit=self.unit,
            metres_per_unit=self.metres_per_unit,
            source_format=self.source_format,
        )

    def rotated(self, r: np.ndarray) -> SourceSkeleton:
        """The same skeleton with the whole world rotated by ``r`` (3, 3) about the origin."""
        r = np.asarray(r, dtype=np.float64)
        return SourceSkeleton(
            names=self.names,
            parents=self.parents,
            offsets=self.offsets @ r.T,
            rest_pos=self.rest_pos @ r.T,
            rest_rot=r @ self.rest_rot @ r.T,
            pos=self.pos @ r.T,
            rot=r @ self.rot @ r.T,
            fps=self.fps,
            is_end=self.is_end,
            unit=self.unit,
            metres_per_unit=self.metres_per_unit,
            source_format=self.source_format,
        )


def guess_unit(leg_length: float) -> tuple[str, float]:
    """Guess a length unit from a hip-to-ankle length in that unit.

    An adult's hip-to-ankle length is about 0.8 m: from 0.2 to 3 the unit is the metre,
    from 30 to 300 the centimetre, from 300 to 3000 the millimetre; otherwise unknown
    (inches would be ambiguous with centimetres for a child, so they are never guessed).

    Returns:
        ``(unit name, metres per unit)``.
    """
    if 0.2 <= leg_length < 3.0:
        return "m", 1.0
    if 30.0 <= leg_length < 300.0:
        return "cm", 0.01
    if 300.0 <= leg_length < 3000.0:
        return "mm", 0.001
    return "unknown", float("nan")


CHANNEL_LIMIT = 1e7
"""The largest magnitude a mocap channel value may have: no rotation in degrees and no
position in a file's unit (millimetres: 10 km) comes near it."""


def check_channel_values(values: np.ndarray, where: str) -> None:
    """Refuse (frames, channels) mocap values beyond :data:`CHANNEL_LIMIT`.

    Raises:
        InputError: naming the frame and the value.
    """
    big = np.abs(values) > CHANNEL_LIMIT
    if big.any():
        f, c = np.argwhere(big)[0]
        raise InputError(
            f"{where}: frame {f} holds {values[f, c]:.4g}, beyond the {CHANNEL_LIMIT:g} no "
            "rotation (deg) or position a mocap file holds can reach"
        )
