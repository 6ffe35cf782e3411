"""Motion from video with known answers: synthesise a clip, estimate it back, score it.

    python examples/estimate_from_video.py [OUT_DIR]

Renders the first 40 frames of a bundled walk at 160x120 with keyframes every 10 frames
(2 degrees of noise), then estimates every frame twice from the video and the keyframes:
the Hermite spline alone, and the patent's torque plus luminance optimisation with its
self-check (the inner keyframes held out in two folds decide, link by link, whether
the refinement or the spline is kept). Prints the errors of both against the truth and
the self-check's line, which needs no truth.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from bodymodel.body import get_body
from bodymodel.camera.pinhole import Camera
from bodymodel.formats.retarget import import_motion
from bodymodel.poses import load_poses
from bodymodel.video import VideoReader
from estimation import evaluate_qpos
from estimation.refine import EstimateSettings, estimate_motion
from estimation.synthetic import synthesise

data = Path(__file__).resolve().parent.parent / "tests" / "data" / "motions"
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="hitogata_"))
out.mkdir(parents=True, exist_ok=True)
truth = import_motion(data / "mixamo_walk.bvh").motion.frames(0, 40)
synth = synthesise(truth, out, every=10, noise_deg=2.0, width=160, height=120, seed=0)

camera = Camera.load(synth.camera)
poses = load_poses(synth.keyframes)
with VideoReader(synth.video) as video:
    frames = video.read(0, video.n_frames)
    fps = video.fps
body = get_body()
print(f"video {synth.video}: {len(frames)} frames {camera.width}x{camera.height}, "
      f"keyframes at {poses.frames.tolist()}")  # fmt: skip
for method in ("spline", "patent"):
    result = estimate_motion(body, camera, frames, poses.frames, poses.qpos, fps,
                             EstimateSettings(method=method), progress=False)  # fmt: skip
    m = evaluate_qpos(result.qpos, truth.qpos, poses.frames, synth.visibility, body)
    print(f"{method:<7} hinge error {m.hinge_deg:5.2f} deg, joint centres {m.mpjpe_mm:5.1f} mm, "
          f"{result.seconds / len(frames):.2f} s per frame")  # fmt: skip
    if result.self_check is not None:
        print(f"        {result.self_check.summary()}")
