"""``hitogata keyframes``: keyframe poses fitted to a video's body landmarks."""

from __future__ import annotations

import argparse

from hitogata import options as opt
from hitogata.cli_util import Subparsers, add_command


def register(sub: Subparsers) -> None:
    p = add_command(
        sub, "keyframes",
        "fit the 30-DOF body to the 2D landmarks at chosen frames and write them as a "
        "keyframe file (the one an animator edits by hand); without a calibrated camera, "
        "guess one and set it on the floor by the body",
        "hitogata keyframes cam01.mp4 --landmarks cam01.npz --camera cam01.json --auto 8 "
        "--out keys.json\n"
        "  hitogata keyframes phone.mp4 --landmarks phone.npz --camera-out phone_cam.json "
        "--every 15 --height 1.68 --out keys.json",
        run)  # fmt: skip
    p.add_argument("video", help="the video the landmarks were made from")
    p.add_argument("--landmarks", required=True, help="landmark file of hitogata landmarks")
    cam = p.add_mutually_exclusive_group(required=True)
    cam.add_argument("--camera", help="the video's camera (.json, e.g. from hitogata camera)")
    cam.add_argument("--camera-out", help="no calibration: guess the camera and write it here")
    p.add_argument("--focal", type=opt.FOCAL_PX,
                   help="with --camera-out: focal length in pixels (default the image's long "
                   "side)")  # fmt: skip
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--every", type=opt.SPACING, help="a keyframe every K frames")
    which.add_argument("--frames", help="keyframes at these frames, e.g. 0,12,40")
    which.add_argument("--auto", type=opt.KEY_COUNT, metavar="N",
                       help="N characteristic frames: the extremes of the motion")  # fmt: skip
    p.add_argument("--height", default="1.75",
                   help="the person's stature in m (default 1.75), or 'floor' with a calibrated "
                   "camera whose world has z up and the floor at z = 0: the stature that puts "
                   "the feet on the floor; written to the keyframe file for estimate")  # fmt: skip
    p.add_argument("--out", required=True, help="output keyframe file (.json)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")


def _frame_list(text: str) -> list[int]:
    from bodymodel.errors import InputError
    from bodymodel.poses import MAX_FRAME

    try:
        frames = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--frames must be comma-separated frame numbers, got {text!r}") from None
    bad = [f for f in frames if not 0 <= f <= MAX_FRAME]
    if bad:
        raise InputError(f"--frames must be frame numbers from 0 to {MAX_FRAME}, got {bad[0]}")
    return frames


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from bodymodel.camera.pinhole import Camera, camera_attitude
    from bodymodel.errors import InputError
    from bodymodel.fileio import OutputSet, check_output_path
    from bodymodel.poses import save_poses
    from estimation.realvideo import (
        FLOOR,
        KeyframeChoice,
        keyframes_from_landmarks,
        load_landmarks,
    )

    stature: float | str = FLOOR
    if args.height.strip().lower() != FLOOR:
        try:
            stature = opt.STATURE(args.height)
        except argparse.ArgumentTypeError:
            raise InputError(
                f"--height must be a stature from 0.5 to 2.5 m or 'floor', got {args.height!r}"
            ) from None
    if args.focal is not None and args.camera_out is None:
        raise InputError("--focal sets the guessed camera's focal length: it needs --camera-out "
                         "(a --camera file has its own)")  # fmt: skip
    out = check_output_path(args.out, (".json",))
    cam_out = check_output_path(args.camera_out, (".json",)) if args.camera_out else None
    outputs = OutputSet([out] + ([cam_out] if cam_out is not None else []), args.force)
    lm = load_landmarks(args.landmarks)
    lm.check_video(args.video)
    frames = None if args.frames is None else tuple(_frame_list(args.frames))
    choice = KeyframeChoice(args.every, frames, args.auto)
    camera = Camera.load(args.camera) if args.camera else None
    fit = keyframes_from_landmarks(lm, choice, camera, stature, args.focal)
    if fit.side_swaps:
        print(
            f"note: left and right swapped back in {fit.side_swaps} (frame, pass) pairs "
            "(the whole body or a limb group)"
        )
    if fit.from_floor:
        print(f"stature from the floor: {fit.height_m:.2f} m (the feet on z = 0; written to "
              f"{out} for hitogata estimate)")  # fmt: skip
    with outputs:
        if cam_out is not None:
            fit.camera.save(outputs.path(cam_out))
        save_poses(outputs.path(out), fit.poses(), fit.height_m)
    if cam_out is not None:
        z, pitch, roll = camera_attitude(fit.camera)
        print(f"wrote {cam_out}: guessed camera, focal {fit.camera.fx:.0f} px, {z:.2f} m above "
              f"the floor the feet stand on, pitch {pitch:+.1f} deg, roll {roll:+.1f} deg")  # fmt: skip
    rep = fit.reprojection_px
    worst = int(np.argmax(rep))
    print(f"wrote {out}: {len(fit.frames)} keyframes at frames {', '.join(map(str, fit.frames))}; "
          f"median reprojection {np.median(rep):.1f} px (worst {rep[worst]:.1f} px at frame "
          f"{fit.frames[worst]}), {fit.seconds_per_key:.2f} s per keyframe")  # fmt: skip
    return 0
