"""Shared fixtures of the estimation tests."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from bodymodel.camera.pinhole import Camera
from bodymodel.poses import load_poses
from bodymodel.video import VideoReader
from estimation.synthetic.synth import synthesise, synthetic_walk


@pytest.fixture(scope="session")
def tiny_walk(tmp_path_factory: pytest.TempPathFactory) -> Callable[[float], dict]:
    """A maker of tiny synthetic videos (96x72, 20 frames of a walk, keyframes every 8):
    ``tiny_walk(noise_deg)`` gives frames, camera, keyframe poses, truth and fps."""

    def make(noise_deg: float) -> dict:
        out = tmp_path_factory.mktemp("tiny")
        motion = synthetic_walk(20)
        cam = Camera.orbit(35, 10, 3.2, (0.3, 0, 0.9), 96, 72)
        synthesise(motion, out, every=8, noise_deg=noise_deg, camera=cam)
        with VideoReader(Path(out) / "video.mp4") as v:
            frames = v.read()
        return {"frames": frames, "camera": cam, "poses": load_poses(Path(out) / "keyframes.json"),
                "truth": np.asarray(motion.qpos), "fps": 30.0}  # fmt: skip

    return make
