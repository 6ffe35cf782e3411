"""``hitogata synth``: a test video with known answers (textured body, camera, keyframes, truth)."""

from __future__ import annotations

import argparse
from pathlib import Path

from bodymodel.errors import InputError
from hitogata.cli import add_command


def register(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub,
        "synth",
        "render a test video of a motion with a twist-revealing texture, and write its "
        "camera, keyframes (every K frames and the last, optionally noisy) and the truth",
        "hitogata synth walk.npz --out synth_walk --every 15 --noise-deg 3 --width 320 --height 240",
        run,
    )
    p.add_argument("motion", help="motion file: .npz, .csv, .bvh or .amc (imported)")
    p.add_argument("--out", required=True, help="output folder (created if its parent exists)")
    p.add_argument("--every", type=int, default=15, help="keyframe spacing in frames (default 15)")
    p.add_argument("--noise-deg", type=float, default=0.0,
                   help="standard deviation of the keyframe angle noise, deg (default 0)")  # fmt: skip
    p.add_argument("--width", type=int, default=320, help="image width in pixels (default 320)")
    p.add_argument("--height", type=int, default=240, help="image height in pixels (default 240)")
    p.add_argument(
        "--camera", help="camera JSON (default: a three-quarter view that frames the path)"
    )
    p.add_argument("--fps", type=float, help="resample the motion to this rate first (Hz)")
    p.add_argument("--frames", type=int, help="use only the first N frames")
    p.add_argument("--seed", type=int, default=0, help="seed of the keyframe noise (default 0)")
    p.add_argument("--force", action="store_true", help="overwrite an existing video in --out")


def run(args: argparse.Namespace) -> int:
    import sys

    from bodymodel.camera import Camera
    from bodymodel.motion_files import load_motion
    from estimation.synth import synthesise
    from hitogata.cli_util import refuse_overwrite

    if args.every < 1:
        raise InputError(f"--every must be at least 1, got {args.every}")
    if not args.noise_deg >= 0:
        raise InputError(f"--noise-deg must be >= 0, got {args.noise_deg}")
    if args.width < 16 or args.height < 16:
        raise InputError(f"the image must be at least 16x16 pixels, got {args.width}x{args.height}")
    out = Path(args.out)
    if not out.parent.is_dir():
        raise InputError(f"output folder {out.parent} does not exist")
    if out.exists() and not out.is_dir():
        raise InputError(f"{out} exists and is not a folder")
    refuse_overwrite(out / "video.mp4", args.force)
    motion = load_motion(args.motion)
    if args.fps is not None:
        motion = motion.resample(args.fps)
    if args.frames is not None:
        if args.frames < 2:
            raise InputError(f"--frames must be at least 2, got {args.frames}")
        motion = motion.frames(0, args.frames)
    if motion.n_frames < 2:
        raise InputError("the motion needs at least 2 frames")
    camera = Camera.load(args.camera) if args.camera else None
    out.mkdir(exist_ok=True)
    res = synthesise(motion, out, every=args.every, noise_deg=args.noise_deg, width=args.width,
                     height=args.height, camera=camera, seed=args.seed, progress=sys.stderr.isatty())  # fmt: skip
    occluded = (res.visibility[:, 1:] < 0.3).mean() * 100
    print(f"wrote {res.video} ({motion.n_frames} frames, {motion.fps:g} fps), {res.camera.name}, "
          f"{res.keyframes.name} ({len(res.key_frames)} keyframes), {res.truth.name}; "
          f"links under 30% visible in {occluded:.0f}% of link-frames")  # fmt: skip
    return 0
