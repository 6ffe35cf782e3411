"""Motion exports beyond npz/csv/bvh: JSON, and MJCF with a ``<keyframe>`` per frame.

JSON (:func:`save_motion_json`), one object::

    {
      "format": "hitogata-motion-json", "version": 1,
      "fps": 30.0, "n_frames": 2,
      "body": {"height_m": 1.75, "mass_kg": 70.0, "sex": "male"},
      "angle_unit": "deg",
      "hinge_names": ["torso_x", "torso_y", ..., "knee_r_z"],
      "frames": [
        {"time_s": 0.0,
         "root_position_m": [0.0, 0.0, 0.93],
         "root_quat_wxyz": [1.0, 0.0, 0.0, 0.0],
         "hinges_deg": [0.0, ...]},
        ...
      ]
    }

Per frame: the pelvis origin (mid hip joint centre) in the world (m), the pelvis
orientation as a unit quaternion (w, x, y, z), and the 30 hinge angles in **degrees**
in ``hinge_names`` order (the order of ``bodymodel.skeleton.HINGE_NAMES``). Numbers
are written with 17 significant digits, so a file read back is the motion exactly.

MJCF (:func:`save_motion_mjcf`): the body's full MJCF (floor, lights, the 30-DOF body)
with a ``<keyframe>`` holding one ``<key name="frame_N" time=... qpos=...>`` per frame
(qpos in MuJoCo order, radians and metres). It loads on its own with
``mujoco.MjModel.from_xml_path``; ``mj_resetDataKeyframe(model, data, k)`` poses frame k.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np

from bodymodel.anthropometry import BodyParams
from bodymodel.builder import body_xml
from bodymodel.errors import InputError
from bodymodel.fileio import load_json, write_text
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES, HINGES, NQ, ROOT_POS, ROOT_QUAT

JSON_FORMAT = "hitogata-motion-json"
JSON_VERSION = 1


def motion_to_json_dict(motion: Motion) -> dict:
    """The JSON structure of the module docstring, as Python objects."""
    q = motion.qpos
    hinges = np.rad2deg(q[:, HINGES])
    frames = [
        {
            "time_s": float(t),
            "root_position_m": q[i, ROOT_POS].tolist(),
            "root_quat_wxyz": q[i, ROOT_QUAT].tolist(),
            "hinges_deg": hinges[i].tolist(),
        }
        for i, t in enumerate(motion.times)
    ]
    b = motion.body
    return {
        "format": JSON_FORMAT,
        "version": JSON_VERSION,
        "fps": motion.fps,
        "n_frames": motion.n_frames,
        "body": {"height_m": b.height_m, "mass_kg": b.mass_kg, "sex": b.sex},
        "angle_unit": "deg",
        "hinge_names": list(HINGE_NAMES),
        "frames": frames,
    }


def save_motion_json(path: str | os.PathLike, motion: Motion) -> None:
    """Write a motion as JSON (format in the module docstring)."""
    # json writes floats with repr (17 significant digits when needed): exact round trip
    write_text(path, json.dumps(motion_to_json_dict(motion), indent=1) + "\n")


def load_motion_json(path: str | os.PathLike) -> Motion:
    """Read a JSON motion written by :func:`save_motion_json`."""
    p = Path(path)
    data = load_json(p)
    if not isinstance(data, dict) or data.get("format") != JSON_FORMAT:
        raise InputError(f"{p} is not a hitogata JSON motion (format {JSON_FORMAT!r})")
    if list(data.get("hinge_names", [])) != list(HINGE_NAMES):
        raise InputError(f"{p}: its hinge_names are not this body's 30 hinges")
    try:
        frames = data["frames"]
        qpos = np.array(
            [f["root_position_m"] + f["root_quat_wxyz"] + f["hinges_deg"] for f in frames],
            dtype=np.float64,
        )
        body = BodyParams(**data["body"]) if "body" in data else BodyParams()
        fps = float(data["fps"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{p}: malformed JSON motion ({exc})") from None
    if qpos.ndim != 2 or qpos.shape[1] != NQ:
        raise InputError(f"{p}: frames must hold {NQ} numbers each, got shape {qpos.shape}")
    qpos[:, HINGES] = np.deg2rad(qpos[:, HINGES])
    return Motion(qpos, fps, body)


def mjcf_with_keyframes(motion: Motion) -> str:
    """The body's MJCF with one ``<key>`` per frame of ``motion``."""
    xml = body_xml(motion.body)
    out = io.StringIO()
    out.write("  <keyframe>\n")
    for i, (t, q) in enumerate(zip(motion.times, motion.qpos, strict=True)):
        # 17 significant digits: MjSpec.to_xml would round keys to 6
        vals = " ".join(f"{v:.17g}" for v in q)
        out.write(f'    <key name="frame_{i}" time="{t:.17g}" qpos="{vals}"/>\n')
    out.write("  </keyframe>\n")
    end = xml.rfind("</mujoco>")
    if end < 0 or "<keyframe" in xml:
        raise InputError("the body MJCF has an unexpected form (no </mujoco> or keys already)")
    return xml[:end] + out.getvalue() + xml[end:]


def save_motion_mjcf(path: str | os.PathLike, motion: Motion) -> None:
    """Write the body MJCF with a keyframe per frame (see the module docstring)."""
    write_text(path, mjcf_with_keyframes(motion))
