"""Where the suite's bundled inputs are: the repository, its test data (motions, videos,
calibrations) and the bundled BVH clips the controls read."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
DATA = REPO / "tests" / "data"
MOTIONS = DATA / "motions"
CAM01_VIDEO = DATA / "video" / "pose2sim_cam01_540x960.mp4"
SPORTS_VIDEO = DATA / "video" / "sports2d_demo_884x498.mp4"
MEDIAPIPE_REF = DATA / "video" / "pose2sim_cam01_540x960_mediapipe.npz"
POSE2SIM_TOML = DATA / "calibration" / "pose2sim_Calib.toml"
SPORTS2D_TOML = DATA / "calibration" / "sports2d_Calib_demo.toml"
BUNDLED_BVH = ("deepmimic_walk.bvh", "deepmimic_run.bvh", "mixamo_walk.bvh", "mocapbank_sample.bvh")
