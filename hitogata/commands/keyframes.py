"""``hitogata keyframes``: keyframe poses fitted to a video's body landmarks."""

from __future__ import annotations

import argparse

from hitogata.cli import add_command


def register(sub: argparse._SubParsersAction) -> None:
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
    p.add_argument("--focal", type=float,
                   help="with --camera-out: focal length in pixels (default the image's long "
                   "side)")  # fmt: skip
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--every", type=int, help="a keyframe every K frames")
    which.add_argument("--frames", help="keyframes at these frames, e.g. 0,12,40")
    which.add_argument("--auto", type=int, metavar="N",
                       help="N characteristic frames: the extremes of the motion")  # fmt: skip
    p.add_argument("--height", default="1.75",
                   help="the person's stature in m (default 1.75), or 'floor' with a calibrated "
                   "camera whose world has z up and the floor at z = 0: the stature that puts "
                   "the feet on the floor; written to the keyframe file for estimate")  # fmt: skip
    p.add_argument("--out", required=True, help="output keyframe file (.json)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")


def _frame_list(text: str) -> list[int]:
    from bodymodel.errors import InputError

    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--frames must be comma-separated frame numbers, got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    from bodymodel.anthropometry import BodyParams
    from bodymodel.body import get_body
    from bodymodel.camera.calibration import undistort_pixels
    from bodymodel.camera.pinhole import Camera, camera_attitude
    from bodymodel.errors import InputError
    from bodymodel.fileio import check_output_path
    from bodymodel.poses import PoseSet, save_poses
    from estimation.acquisition.auto_keyframes import (
        auto_keyframes,
        every_keyframes,
        listed_keyframes,
    )
    from estimation.realvideo.camera_guess import guess_camera, level_on_floor
    from estimation.realvideo.keyframe_fit import FITTED_KEY_WEIGHT, fit_keyframes
    from estimation.realvideo.landmarks import load_landmarks
    from estimation.realvideo.sides import landmarks_with_consistent_sides
    from estimation.realvideo.stature import stature_from_floor
    from hitogata.cli_util import refuse_overwrite

    floor = args.height.strip().lower() == "floor"
    if floor and args.camera_out:
        raise InputError("--height floor needs a calibrated camera (--camera): a guessed "
                         "camera's floor is where the feet are, so it cannot tell the stature")  # fmt: skip
    try:
        height = 1.75 if floor else float(args.height)
    except ValueError:
        raise InputError(f"--height must be metres or 'floor', got {args.height!r}") from None

    out = check_output_path(args.out, (".json",))
    refuse_overwrite(out, args.force)
    cam_out = None
    if args.camera_out:
        cam_out = check_output_path(args.camera_out, (".json",))
        refuse_overwrite(cam_out, args.force)
    lm = load_landmarks(args.landmarks)
    lm.check_video(args.video)
    lm, swaps = landmarks_with_consistent_sides(lm)
    if swaps:
        print(f"note: left and right swapped back in {swaps} (frame, pass) pairs "
              "(the whole body or a limb group)")
    w, h = lm.image_size
    if args.camera:
        camera = Camera.load(args.camera)
        if camera.size != (w, h):
            raise InputError(f"the camera is {camera.width}x{camera.height} but the video is "
                             f"{w}x{h}")  # fmt: skip
    else:
        camera = guess_camera(w, h, args.focal)
    if args.every is not None:
        frames = every_keyframes(lm.detected, args.every)
    elif args.frames is not None:
        frames = listed_keyframes(lm.detected, _frame_list(args.frames))
    else:
        frames = auto_keyframes(lm.landmarks, lm.confidence, lm.detected, args.auto)
    if not 0.5 <= height <= 2.5:
        raise InputError(f"--height must be a stature in metres (0.5-2.5), got {height:g}")
    body = get_body(BodyParams(height_m=height))
    pixels = undistort_pixels(camera, lm.landmarks[frames])
    t0 = time.perf_counter()
    fit = fit_keyframes(body, camera, pixels, lm.confidence[frames], lm.world[frames])
    sec = (time.perf_counter() - t0) / len(frames)
    qpos = fit.qpos
    if floor:
        height, qpos = stature_from_floor(camera, body, qpos)
        if not 0.5 <= height <= 2.5:
            raise InputError(f"--height floor: the feet on the floor make the person "
                             f"{height:.2f} m tall; give the stature in metres")  # fmt: skip
        print(f"stature from the floor: {height:.2f} m (the feet on z = 0; written to {out} "
              "for hitogata estimate)")  # fmt: skip
    if cam_out is not None:
        camera, qpos = level_on_floor(camera, body, qpos)
        camera.save(cam_out)
        z, pitch, roll = camera_attitude(camera)
        print(f"wrote {cam_out}: guessed camera, focal {camera.fx:.0f} px, {z:.2f} m above the "
              f"floor the feet stand on, pitch {pitch:+.1f} deg, roll {roll:+.1f} deg")  # fmt: skip
    # fitted poses are starts a few degrees off, not an animator's exact poses: the
    # estimate frees keyframes of weight below 1 (set one's weight to 1 to hold it)
    save_poses(out, PoseSet(frames, qpos, np.ones(len(frames), bool),
                            np.full(len(frames), FITTED_KEY_WEIGHT), lm.fps), height)  # fmt: skip
    worst = int(np.argmax(fit.reprojection_px))
    print(f"wrote {out}: {len(frames)} keyframes at frames {', '.join(map(str, frames))}; "
          f"median reprojection {np.median(fit.reprojection_px):.1f} px (worst "
          f"{fit.reprojection_px[worst]:.1f} px at frame {frames[worst]}), {sec:.2f} s per "
          "keyframe")  # fmt: skip
    return 0
