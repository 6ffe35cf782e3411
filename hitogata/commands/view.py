"""``hitogata view``: play a motion in the MuJoCo viewer."""

from __future__ import annotations

import argparse

from hitogata import options as opt
from hitogata.cli_util import Subparsers, add_command


def register(sub: Subparsers) -> None:
    p = add_command(
        sub,
        "view",
        "play a motion in the MuJoCo viewer (space pause, arrows step, Home start, +/- speed)",
        "hitogata view walk.npz --speed 0.5 --loop",
        run,
    )
    p.add_argument("motion", help="motion file (.npz, .csv, .bvh, .amc)")
    p.add_argument("--speed", type=opt.SPEED, default=1.0, help="playback speed factor (default 1)")
    p.add_argument("--loop", action="store_true", help="start again after the last frame")
    p.add_argument("--camera", help="camera JSON file to look through (default: track the pelvis)")
    p.add_argument("--exit-after", type=opt.SECONDS, metavar="S",
                   help="close the viewer after S seconds (scripts, tests)")  # fmt: skip
    p.add_argument("--frames-to-file", metavar="F.json",
                   help="record the frames shown and keys received to F.json on exit")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    from bodymodel.camera.pinhole import Camera
    from bodymodel.formats.motion_files import load_motion
    from hitogata.viewer import has_display, play

    if not has_display():
        # checked before anything else: GLFW would end the process without a display
        from bodymodel.errors import InputError

        raise InputError(
            "no display: the viewer needs an X11 or Wayland display (DISPLAY / WAYLAND_DISPLAY "
            "unset); use `hitogata render` for a video instead"
        )
    motion = load_motion(args.motion)
    camera = Camera.load(args.camera) if args.camera else None
    state = play(motion, speed=args.speed, loop=args.loop, camera=camera,
                 exit_after_s=args.exit_after, frames_to_file=args.frames_to_file)  # fmt: skip
    print(f"viewer closed at frame {state.frame} of {motion.n_frames}")
    return 0
