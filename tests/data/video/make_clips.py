"""Make the short real clips in this folder from the footage in ``../shared/video/``.

Run from the repository root: ``.venv/bin/python tests/data/video/make_clips.py
/work/shared/video``. Each clip is cut, downscaled with OpenCV's area filter and encoded
as H.264 (yuv420p, CRF 23) with ffmpeg from imageio-ffmpeg.
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import imageio_ffmpeg
import numpy as np

HERE = Path(__file__).resolve().parent

# (source under the shared folder, output name, source frames, output size (w, h), fps)
CLIPS = (
    ("pose2sim_single_person/cam01.mp4", "pose2sim_cam01_540x960.mp4", range(0, 60, 2),
     (540, 960), 30.0),
    ("sports2d_demo/demo.mp4", "sports2d_demo_884x498.mp4", range(100, 130), (884, 498), 30.0),
)  # fmt: skip


def cut(src: Path, dst: Path, frames: range, size: tuple[int, int], fps: float) -> None:
    """Write ``frames`` of ``src`` resized to ``size`` (w, h) as ``dst`` at ``fps``."""
    gen = imageio_ffmpeg.read_frames(str(src))
    w, h = next(gen)["size"]
    writer = imageio_ffmpeg.write_frames(
        str(dst), size, fps=fps, codec="libx264", pix_fmt_out="yuv420p", quality=None,
        output_params=["-crf", "23", "-preset", "slow"], macro_block_size=2,
        ffmpeg_log_level="error",
    )  # fmt: skip
    writer.send(None)
    wanted = set(frames)
    for i, raw in enumerate(gen):
        if i in wanted:
            rgb = np.frombuffer(raw, np.uint8).reshape(h, w, 3)
            writer.send(np.ascontiguousarray(cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)))
        if i >= frames[-1]:
            break
    gen.close()
    writer.close()


def main(shared: str) -> None:
    for src, name, frames, size, fps in CLIPS:
        cut(Path(shared) / src, HERE / name, frames, size, fps)
        print(f"{name}: {len(frames)} frames, {(HERE / name).stat().st_size / 1e3:.0f} kB")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "/work/shared/video")
