"""``hitogata landmarks``: one person's 2D and 3D body landmarks and masks over a video."""

from __future__ import annotations

import argparse

from hitogata.cli_util import Subparsers, add_command, refuse_overwrite


def register(sub: Subparsers) -> None:
    p = add_command(
        sub,
        "landmarks",
        "find one person in a video and write their 33 body landmarks per frame (pixels, "
        "confidence, the model's metric 3D landmarks) and person masks, with MediaPipe's "
        "BlazePose on the CPU; frames without the person are flagged, never filled in",
        "hitogata landmarks clip.mp4 --out clip_landmarks.npz --person largest\n"
        "  hitogata landmarks two_people.mp4 --out right.npz --person 1",
        run,
    )
    p.add_argument("video", help="the video (anything ffmpeg reads)")
    p.add_argument("--out", required=True, help="output landmark file (.npz)")
    p.add_argument("--person", default="largest",
                   help="who, when several people are in view: largest, centre, or an index "
                   "among the people of the first frame with anyone, left to right from 0 "
                   "(default largest)")  # fmt: skip
    p.add_argument("--no-cache", action="store_true",
                   help="neither read nor write the per-video cache "
                   "($XDG_CACHE_HOME/hitogata/landmarks, default ~/.cache)")  # fmt: skip
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")


def run(args: argparse.Namespace) -> int:
    import sys

    from bodymodel.fileio import check_output_path
    from estimation.realvideo import extract_landmarks, save_landmarks
    from estimation.realvideo.people import format_ranges, missing_ranges, parse_person

    out = check_output_path(args.out, (".npz",))
    refuse_overwrite(out, args.force)
    person = parse_person(args.person)
    run = extract_landmarks(
        args.video, person, use_cache=not args.no_cache, progress=sys.stderr.isatty()
    )
    lm = run.landmarks
    save_landmarks(out, lm)
    found = int(lm.detected.sum())
    missing = missing_ranges(lm.detected)
    lost = ""
    if missing:
        n = lm.n_frames - found
        lost = f"; not found in {n} frame{'s' if n > 1 else ''} ({format_ranges(missing)})"
    if run.cached:
        how = f"from the cache in {run.setup_s:.2f} s"
    else:
        people = f"{run.people} {'person' if run.people == 1 else 'people'}"
        how = (f"{run.seconds_per_frame * 1e3:.0f} ms per frame plus {run.setup_s:.1f} s to "
               f"start; {people} in frame {run.first_frame}")  # fmt: skip
    print(f"wrote {out}: person {lm.person} in {found}/{lm.n_frames} frames{lost} ({how})")
    return 0
