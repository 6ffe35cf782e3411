"""The inputs of ``run.sh``: files damaged in the ways issue 26 lists.

Run in the scratch folder ``run.sh`` makes; writes every file there.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from bodymodel.formats.motion_files import CSV_COLUMNS, load_motion, save_motion

DATA = Path(__file__).resolve().parents[3] / "tests" / "data"


def _poses(doc: dict, name: str) -> None:
    Path(name).write_text(json.dumps(doc))


def motions() -> None:
    """Motion files: the walk, and damaged copies of it."""
    m = load_motion(DATA / "motions" / "mixamo_walk.bvh")
    save_motion(Path("walk.npz"), m)
    np.savez("strings.npz", qpos=np.full((5, 37), "a"), fps=np.float64(30))
    q = np.array(m.qpos)
    q[3, 10] = 1e300
    np.savez("hinge1e300.npz", qpos=q, fps=np.float64(30))
    np.savez("fps1e300.npz", qpos=np.array(m.qpos), fps=np.float64(1e300))
    np.savez("still.npz", qpos=np.tile(m.qpos[:1], (40, 1)), fps=np.float64(30))
    Path("empty.npz").write_bytes(b"")
    whole = Path("walk.npz").read_bytes()
    Path("trunc.npz").write_bytes(whole[: len(whole) // 2])
    Path("png.npz").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(100))
    Path("header.csv").write_text("# hitogata-motion fps=30\n" + ",".join(CSV_COLUMNS) + "\n")
    bvh = (DATA / "motions" / "mixamo_walk.bvh").read_text()
    Path("ft.bvh").write_text(re.sub(r"Frame Time:\s*\S+", "Frame Time: 1e-300", bvh))
    amc = (DATA / "motions" / "cmu_playground.amc").read_text()
    Path("cut.amc").write_text(amc[: len(amc) // 2 - 200])


def calibrations() -> None:
    """OpenCV YAML files that are empty, badly indented or not YAML."""
    Path("empty.yml").write_text("")
    Path("badindent.yml").write_text(
        "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n  cols: 3\n dt: d\n"
    )
    Path("notyaml.yml").write_text("{{{{ this is : not [ yaml\n")


def pose_files() -> None:
    """Storyboards and keyframe files with the bad values the issue lists."""
    depth = 100_000
    Path("deep.json").write_text("[" * depth + "]" * depth)
    two = [{"frame": 0}, {"frame": 10}]
    _poses({"format": "hitogata-poses", "fps": 30, "poses": [{"frame": 0}, {"frame": 10**30}]},
           "frame1e30.json")  # fmt: skip
    _poses({"format": "hitogata-poses", "fps": 30, "poses": [{"frame": 0}, {"frame": 10**8}]},
           "frame1e8.json")  # fmt: skip
    _poses({"format": "hitogata-poses", "fps": 0, "poses": two}, "fps0.json")
    for name, h in (("hnan", float("nan")), ("hneg", -1.7), ("hstr", "tall")):
        _poses({"format": "hitogata-poses", "height_m": h, "poses": two}, f"{name}.json")
    pose = {"frame": 0, "root_position_m": [0, 0, 0.9], "root_quat_wxyz": [1, 0, 0, 0],
            "root_orientation_deg": [float("nan"), 0, 0]}  # fmt: skip
    _poses({"format": "hitogata-poses", "poses": [pose, {"frame": 10}]}, "nanypr.json")
    _poses({"format": "not-ours", "poses": two}, "foreign.json")


if __name__ == "__main__":
    motions()
    calibrations()
    pose_files()
