"""Motion files: ``.npz`` (full precision), ``.csv`` (degrees and metres, a header).

BVH, ASF/AMC import and BVH export live in :mod:`bodymodel.formats.bvh` and
:mod:`bodymodel.formats.acclaim`; :func:`load_motion` dispatches on the extension.

NPZ keys: ``qpos`` (T, 37) float64 in the model's order (``qpos_names``), ``fps``,
``joint_names`` (the 30 hinges), ``qpos_names``, ``height_m``, ``mass_kg``, ``sex``,
``format`` (``"hitogata-motion"``) and ``version``.

CSV columns: ``frame``, ``time_s``, ``root_x_m``, ``root_y_m``, ``root_z_m``,
``root_yaw_deg``, ``root_pitch_deg``, ``root_roll_deg`` (intrinsic z-y'-x'' Euler angles
of the pelvis in the world), then ``<hinge>_deg`` for the 30 hinges. A first comment line
``# hitogata motion fps=30 height_m=1.75 mass_kg=70 sex=male`` carries the rest.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from bodymodel.anthropometry import BodyParams
from bodymodel.errors import InputError
from bodymodel.fileio import load_npz, require_file, save_npz, write_text
from bodymodel.motion import Motion
from bodymodel.rotations import yaw_pitch_roll
from bodymodel.skeleton import HINGE_NAMES, HINGES, NQ, QPOS_NAMES, ROOT_POS, ROOT_QUAT

FORMAT = "hitogata-motion"
VERSION = 1
CSV_COLUMNS = (
    "frame", "time_s", "root_x_m", "root_y_m", "root_z_m",
    "root_yaw_deg", "root_pitch_deg", "root_roll_deg",
    *(f"{h}_deg" for h in HINGE_NAMES),
)  # fmt: skip


def body_arrays(params: BodyParams) -> dict[str, np.ndarray]:
    """The body parameters as npz entries."""
    return {
        "height_m": np.float64(params.height_m),
        "mass_kg": np.float64(params.mass_kg),
        "sex": np.str_(params.sex),
    }


def body_from_arrays(data: dict[str, np.ndarray]) -> BodyParams:
    """Body parameters stored by :func:`body_arrays` (the default body when absent)."""
    if "height_m" not in data:
        return BodyParams()
    return BodyParams(
        scalar(data, "height_m"), scalar(data, "mass_kg"), str(data.get("sex", "male"))
    )


def scalar(data: dict[str, np.ndarray], key: str) -> float:
    """The one number stored under ``key`` of an npz file's arrays."""
    value = data.get(key)
    if value is None:
        raise InputError(f"lacks {key}")
    arr = np.asarray(value)
    if arr.size != 1 or arr.dtype.kind not in "biuf":
        raise InputError(f"{key} must be one number, got {arr.dtype.name} of shape {arr.shape}")
    return float(arr.reshape(()))


def save_motion_npz(path: str | os.PathLike, motion: Motion, **extra: object) -> None:
    """Write a motion as ``.npz`` at full precision; ``extra`` arrays are stored beside it
    (an estimate's ``start_frame`` and ``key_frames``, say)."""
    save_npz(
        path,
        **extra,
        qpos=motion.qpos,
        fps=np.float64(motion.fps),
        joint_names=np.array(HINGE_NAMES),
        qpos_names=np.array(QPOS_NAMES),
        format=np.str_(FORMAT),
        version=np.int64(VERSION),
        **body_arrays(motion.body),
    )


def load_motion_npz(path: str | os.PathLike) -> Motion:
    """Read a motion ``.npz``; checks its shape, names and values."""
    data = load_npz(path, required=("qpos", "fps"))
    if "format" in data and str(data["format"]) != FORMAT:
        raise InputError(f"{path} is a {str(data['format'])!r} file, not a motion ({FORMAT})")
    qpos = data["qpos"]
    if qpos.dtype.kind not in "biuf":
        raise InputError(f"{path}: qpos must hold numbers, not {qpos.dtype.name} values")
    if qpos.ndim != 2 or qpos.shape[1] != NQ:
        raise InputError(
            f"{path}: qpos has shape {qpos.shape}, but the body has nq = {NQ} "
            "(root position 3, quaternion 4, 30 hinges)"
        )
    if "joint_names" in data and tuple(
        str(n) for n in np.atleast_1d(data["joint_names"])
    ) != HINGE_NAMES:
        raise InputError(f"{path}: its joint_names are not this body's 30 hinges")
    try:
        return Motion(qpos, scalar(data, "fps"), body_from_arrays(data))
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


def save_motion_csv(path: str | os.PathLike, motion: Motion) -> None:
    """Write a motion as CSV: one row per frame, degrees and metres."""
    t = motion.n_frames
    table = np.column_stack(
        [
            np.arange(t),
            motion.times,
            motion.root_pos,
            yaw_pitch_roll(motion.root_quat, degrees=True),
            np.rad2deg(motion.hinges),
        ]
    )
    b = motion.body
    buf = io.StringIO()
    buf.write(
        f"# {FORMAT} fps={motion.fps:.17g} height_m={b.height_m:.17g} "
        f"mass_kg={b.mass_kg:.17g} sex={b.sex}\n"
    )
    buf.write(",".join(CSV_COLUMNS) + "\n")
    np.savetxt(buf, table, delimiter=",", fmt="%.17g")
    write_text(path, buf.getvalue())


def load_motion_csv(path: str | os.PathLike) -> Motion:
    """Read a CSV written by :func:`save_motion_csv`."""
    p = require_file(path)
    lines = p.read_text(errors="replace").splitlines()
    meta: dict[str, str] = {}
    if lines and lines[0].startswith("#"):
        meta = dict(tok.split("=", 1) for tok in lines[0][1:].split() if "=" in tok)
        lines = lines[1:]
    if not lines or tuple(lines[0].strip().split(",")) != CSV_COLUMNS:
        raise InputError(
            f"{p}: not a hitogata motion CSV (expected the header {CSV_COLUMNS[:4]}...)"
        )
    if not any(ln.strip() for ln in lines[1:]):
        raise InputError(f"{p}: has a header but no frames")
    try:
        table = np.loadtxt(io.StringIO("\n".join(lines[1:])), delimiter=",", ndmin=2)
        fps = float(meta.get("fps", "nan"))
        if "fps" not in meta:
            dt = np.diff(table[:, 1])
            fps = 1.0 / float(np.median(dt)) if len(dt) else 30.0
        body = BodyParams(
            float(meta.get("height_m", 1.75)), float(meta.get("mass_kg", 70.0)),
            meta.get("sex", "male"),
        )  # fmt: skip
    except ValueError as exc:
        raise InputError(f"{p}: {exc}") from None
    if table.shape[1] != len(CSV_COLUMNS):
        raise InputError(f"{p}: rows have {table.shape[1]} values, expected {len(CSV_COLUMNS)}")
    if not np.isfinite(table).all():
        raise InputError(f"{p}: contains a non-finite value")
    qpos = np.empty((len(table), NQ))
    qpos[:, ROOT_POS] = table[:, 2:5]
    rot = Rotation.from_euler("ZYX", table[:, 5:8], degrees=True)
    qpos[:, ROOT_QUAT] = rot.as_quat(scalar_first=True)
    qpos[:, HINGES] = np.deg2rad(table[:, 8:])
    return Motion.from_qpos(qpos, fps, body)


def load_motion(path: str | os.PathLike, **import_options: object) -> Motion:
    """Read a motion from ``.npz`` or ``.csv``, or import a ``.bvh`` / ``.amc``.

    Args:
        path: the file.
        import_options: passed to the BVH/AMC importer (``asf``, ``name_map``, ``fps``).
    """
    p = Path(path)
    ext = p.suffix.lower()
    if ext == ".npz":
        return load_motion_npz(p)
    if ext == ".csv":
        return load_motion_csv(p)
    if ext == ".json":
        from bodymodel.formats.exports import load_motion_json

        return load_motion_json(p)
    if ext in (".bvh", ".amc"):
        from bodymodel.formats.retarget import import_motion

        return import_motion(p, **import_options).motion
    raise InputError(
        f"unknown motion file type {ext or '(none)'!r} for {p}; use .npz, .csv, .bvh or .amc"
    )


def save_motion(path: str | os.PathLike, motion: Motion) -> None:
    """Write ``.npz``, ``.csv`` or ``.bvh`` by the extension of ``path``."""
    ext = Path(path).suffix.lower()
    if ext == ".npz":
        save_motion_npz(path, motion)
    elif ext == ".csv":
        save_motion_csv(path, motion)
    elif ext == ".bvh":
        from bodymodel.formats.bvh import save_bvh

        save_bvh(path, motion)
    else:
        raise InputError(f"unknown motion file type {ext or '(none)'!r}; use .npz, .csv or .bvh")
