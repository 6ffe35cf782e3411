"""The fixtures: the shared, valid inputs every case starts from (motions in every format,
a synth and its spline estimate, cameras, calibrations, landmarks, an ICA), built once
per run, in-process, by :func:`build_fixtures`, and made read-only."""

from __future__ import annotations

import contextlib
import io
import json
import re
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from benchmarks.fuzz.paths import CAM01_VIDEO, MEDIAPIPE_REF, MOTIONS, POSE2SIM_TOML, REPO

YAML_CALIBRATION = """%YAML:1.0
---
image_width: 1920
image_height: 1080
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1500., 0., 959.5, 0., 1500., 539.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0.05, -0.12, 0., 0., 0.03 ]
rvec: [ 1.2, -1.2, 1.2 ]
tvec: [ 0.1, 1.2, 4.0 ]
"""

STORYBOARD = {
    "format": "hitogata-poses",
    "fps": 30,
    "poses": [
        {"frame": 0, "root_position_m": [0.0, 0.0, 0.93], "root_orientation_deg": [0, 0, 0],
         "joints_deg": {"hip_l_y": -25.0, "knee_l_y": 40.0}},
        {"frame": 10, "joints_deg": {"hip_l_y": 10.0, "knee_r_y": 30.0}},
        {"frame": 20, "root_position_m": [0.9, 0.0, 0.93], "joints_deg": {"hip_l_y": -5.0},
         "weight": 0.5, "comment": "fixed by hand"},
    ],
}  # fmt: skip


@dataclass(frozen=True)
class Fixtures:
    """The shared, valid inputs (absolute paths under ``root``)."""

    root: Path

    def __getattr__(self, name: str) -> Path:
        if name in FIXTURE_FILES:
            return self.root / FIXTURE_FILES[name]
        raise AttributeError(name)

    def read(self, name: str) -> bytes:
        """The bytes of fixture ``name``."""
        return getattr(self, name).read_bytes()


FIXTURE_FILES = {
    "walk": "walk.npz",  # deepmimic walk, 39 frames at 30 fps
    "short": "short.npz",  # deepmimic run at 10 fps: 9 frames
    "long": "long.npz",  # mocapbank sample, 455 frames at 30 fps (signal cases)
    "still": "still.npz",  # standing still, 40 frames
    "two": "two.npz",  # 2 frames
    "tall": "tall.npz",  # the walk on a 1.95 m body
    "walk_csv": "walk.csv",
    "walk_json": "walk.json",
    "walk_bvh": "walk.bvh",  # our own BVH export
    "ica": "ica.npz",
    "story": "story.json",
    "syn_dir": "syn",
    "syn_video": "syn/video.mp4",  # synth of short.npz, 64x48, keyframes every 4
    "syn_camera": "syn/camera.json",
    "keys": "syn/keyframes.json",
    "truth": "syn/truth.npz",
    "est": "est.npz",  # spline estimate of syn
    "cam": "cam.json",  # pose2sim cam01 at 540x960
    "landmarks": "landmarks.npz",  # cam01 landmarks, from the MediaPipe reference
    "clip": "clip.mp4",  # the first 6 frames of cam01
    "amc": "play.amc",  # the first 40 frames of the CMU playground clip
    "asf": "play.asf",
    "yaml": "calib.yml",
    "name_map": "plain_map.json",
    "png": "image.png",
    "curve": "curve.txt",  # 39 numbers, one per frame of the walk
}


def _cli(argv: Sequence[str]) -> None:
    from hitogata.cli import main

    with contextlib.redirect_stdout(io.StringIO()):
        code = main(list(argv))
    if code != 0:
        raise RuntimeError(f"fixture step failed ({code}): hitogata {' '.join(argv)}")


def _motion_fixtures(fx: Fixtures) -> None:
    from bodymodel import Motion, get_body
    from bodymodel.anthropometry import BodyParams
    from bodymodel.formats.motion_files import load_motion, save_motion

    _cli(["import", str(MOTIONS / "deepmimic_walk.bvh"), "--out", str(fx.walk)])
    _cli(["import", str(MOTIONS / "deepmimic_run.bvh"), "--fps", "10", "--out", str(fx.short)])
    _cli(["import", str(MOTIONS / "mocapbank_sample.bvh"), "--out", str(fx.long)])
    for name in ("walk_csv", "walk_json", "walk_bvh"):
        _cli(["export", str(fx.walk), "--out", str(getattr(fx, name))])
    q = np.tile(get_body().standing_qpos(), (40, 1))
    save_motion(fx.still, Motion(q, 30.0))
    walk = load_motion(fx.walk)
    save_motion(fx.two, Motion(walk.qpos[:2], walk.fps))
    save_motion(fx.tall, Motion(walk.qpos, walk.fps, BodyParams(1.95, 80.0, "male")))
    fx.curve.write_text("\n".join(f"{np.sin(k / 5):.6f}" for k in range(walk.n_frames)) + "\n")


def _acclaim_fixtures(fx: Fixtures) -> None:
    shutil.copyfile(MOTIONS / "cmu_playground.asf", fx.asf)
    text = (MOTIONS / "cmu_playground.amc").read_text()
    frames = re.split(r"(?m)^(?=\d+\s*$)", text)
    fx.amc.write_text("".join(frames[:41]))  # the header, then 40 frames


def _landmark_fixtures(fx: Fixtures) -> None:
    from bodymodel.video import VideoReader, write_video
    from estimation.realvideo.landmarks import (
        Landmarks,
        VideoSignature,
        mask_size,
        save_landmarks,
    )

    ref = np.load(MEDIAPIPE_REF)
    n = len(ref["detected"])
    w, h = (int(v) for v in ref["image_size"])
    mw, mh = mask_size((w, h))
    lm = Landmarks(landmarks=ref["landmarks"], z=ref["z"], confidence=ref["visibility"],
                   presence=np.where(ref["detected"][:, None], 1.0, np.nan) * np.ones((n, 33)),
                   world=ref["world"], detected=ref["detected"].astype(bool),
                   mask=np.zeros((n, mh, mw), np.uint8), fps=30.0, image_size=(w, h),
                   video=VideoSignature.of(CAM01_VIDEO), model="mediapipe-reference",
                   model_sha256="0" * 64, person="largest")  # fmt: skip
    save_landmarks(fx.landmarks, lm)
    with VideoReader(CAM01_VIDEO, rgb=True) as reader:
        frames = [np.array(reader.frame(i)) for i in range(6)]
    write_video(fx.clip, frames, 30.0)


def _small_fixtures(fx: Fixtures) -> None:
    import imageio.v3 as iio

    fx.png.write_bytes(iio.imwrite("<bytes>", np.full((8, 8, 3), 200, np.uint8), extension=".png"))
    fx.story.write_text(json.dumps(STORYBOARD, indent=1) + "\n")
    fx.yaml.write_text(YAML_CALIBRATION)
    maps = json.loads((REPO / "bodymodel" / "formats" / "name_maps.json").read_text())["maps"]
    plain = next(m for m in maps if m["name"] == "plain")
    fx.name_map.write_text(json.dumps({**plain, "name": "my_plain"}, indent=1) + "\n")


def build_fixtures(root: Path) -> Fixtures:
    """Make every fixture under ``root`` (an empty folder), in-process; a few seconds."""
    fx = Fixtures(root)
    _motion_fixtures(fx)
    _acclaim_fixtures(fx)
    _small_fixtures(fx)
    _landmark_fixtures(fx)
    _cli(["ica", "fit", str(fx.walk), "--out", str(fx.ica)])
    _cli(["synth", str(fx.short), "--out", str(fx.syn_dir), "--width", "64", "--height", "48",
          "--every", "4"])  # fmt: skip
    _cli(["estimate", str(fx.syn_video), "--keyframes", str(fx.keys), "--camera",
          str(fx.syn_camera), "--out", str(fx.est), "--method", "spline", "--quiet"])  # fmt: skip
    _cli(["camera", "--from", str(POSE2SIM_TOML), "--name", "cam01", "--scale", "0.5",
          "--out", str(fx.cam)])  # fmt: skip
    for p in root.rglob("*"):
        if p.is_file():
            p.chmod(0o444)
    return fx
