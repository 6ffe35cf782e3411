"""The whole pipeline on the data shipped in the repository (``hitogata demo``).

Every step runs a ``hitogata`` verb in-process, exactly as a user would type it, so the
demo doubles as a worked example: the commands are printed as they run.
"""

from __future__ import annotations

import shlex
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from bodymodel.errors import HitogataError

REPO = Path(__file__).resolve().parent.parent
DATA = REPO / "tests" / "data" / "motions"
VIDEO = REPO / "tests" / "data" / "video" / "pose2sim_cam01_540x960.mp4"
CALIB = REPO / "tests" / "data" / "calibration" / "pose2sim_Calib.toml"


def run_verb(argv: Sequence[str]) -> None:
    """Run one ``hitogata`` command line; raise if it fails."""
    from hitogata.cli import main

    print(f"\n$ hitogata {shlex.join(argv)}", flush=True)
    start = time.perf_counter()
    code = main(list(argv))
    if code != 0:
        raise HitogataError(f"demo step failed with exit code {code}: hitogata {shlex.join(argv)}")
    print(f"  ({time.perf_counter() - start:.1f} s)", flush=True)


def demo_steps(out: Path, n_components: int | None = None) -> list[list[str]]:
    """The command lines of the demo, writing under ``out``.

    ``n_components`` is the ICA's component count, known once ``ica fit`` has run; the
    steps that depend on it are left out while it is ``None``.
    """

    def o(name: str) -> str:
        return str(out / name)

    steps = _motion_steps(o)
    if n_components is None:
        return steps
    return steps + _component_steps(o, n_components) + _video_steps(o) + _real_footage_steps(o)


_Out = Callable[[str], str]
"""A file name under the demo's output folder, as a command-line argument."""


def _motion_steps(o: _Out) -> list[list[str]]:
    """The body and a real motion on it: torques, renders, a plot, a BVH, its ICA."""
    walk = DATA / "mixamo_walk.bvh"
    return [
        # 1. the body and a real motion on it
        ["body", "--out", o("body.xml"), "--force"],
        ["import", str(walk), "--out", o("walk.npz"), "--force"],
        ["info", o("walk.npz")],
        # 2. joint torques, both ways and cross-checked
        ["torques", o("walk.npz"), "--out", o("torques.csv"), "--check", "--force"],
        ["torques", o("walk.npz"), "--out", o("torques_fixed.npz"), "--fixed-base",
         "--method", "newton-euler", "--force"],
        # 3. see it: two viewpoints, a plot, a BVH for Blender
        ["render", o("walk.npz"), "--out", o("walk_side.mp4"), "--azimuth", "90",
         "--elevation", "10", "--follow", "--width", "480", "--height", "360", "--force"],
        ["render", o("walk.npz"), "--out", o("walk_front.mp4"), "--azimuth", "20",
         "--elevation", "15", "--follow", "--width", "480", "--height", "360", "--force"],
        ["plot", o("walk.npz"), "--out", o("walk_angles.png"), "--force"],
        ["export", o("walk.npz"), "--out", o("walk.bvh"), "--force"],
        # 4. motion components (ICA): Fig. 3, Fig. 4, an edit
        ["ica", "fit", o("walk.npz"), "--out", o("walk_ica.npz"), "--force"],
        ["ica", "plot", o("walk_ica.npz"), o("walk.npz"), "--out", o("fig3_ica.png"), "--force"],
    ]  # fmt: skip


def _component_steps(o: _Out, n_components: int) -> list[list[str]]:
    """Each independent component of the walk isolated and rendered (Fig. 4)."""
    steps: list[list[str]] = []
    for c in range(1, n_components + 1):
        steps += [
            ["ica", "isolate", o("walk.npz"), "--ica", o("walk_ica.npz"), "--component", str(c),
             "--out", o(f"walk_ic{c}.npz"), "--force"],
            ["render", o(f"walk_ic{c}.npz"), "--out", o(f"walk_ic{c}.mp4"), "--azimuth", "60",
             "--elevation", "10", "--follow", "--width", "320", "--height", "240", "--fast",
             "--force"],
        ]  # fmt: skip
    return steps


def _video_steps(o: _Out) -> list[list[str]]:
    """Motion from a synthetic video with known answers, scored, drawn over the video;
    the estimate's components and an edit of the walk's."""
    return [
        # 5. motion from video: a synthetic video with known answers, estimated back
        ["synth", o("walk.npz"), "--out", o("synth"), "--every", "10", "--noise-deg", "2",
         "--seed", "0", "--force"],
        ["estimate", o("synth/video.mp4"), "--keyframes", o("synth/keyframes.json"),
         "--camera", o("synth/camera.json"), "--method", "spline", "--out",
         o("estimate_spline.npz"), "--force"],
        ["estimate", o("synth/video.mp4"), "--keyframes", o("synth/keyframes.json"),
         "--camera", o("synth/camera.json"), "--method", "patent", "--out", o("estimate.npz"),
         "--report", o("estimate_report.json"), "--force"],
        ["evaluate", o("estimate_spline.npz"), o("synth/truth.npz")],
        ["evaluate", o("estimate.npz"), o("synth/truth.npz")],
        ["render", o("estimate.npz"), "--out", o("estimate_overlay.mp4"), "--camera",
         o("synth/camera.json"), "--overlay", o("synth/video.mp4"), "--alpha", "0.5",
         "--fast", "--force"],
        # and the components of the estimate
        ["ica", "fit", o("estimate.npz"), "--out", o("estimate_ica.npz"), "--force"],
        ["ica", "plot", o("estimate_ica.npz"), o("estimate.npz"), "--out",
         o("estimate_fig3.png"), "--force"],
        ["ica", "edit", o("walk.npz"), "--ica", o("walk_ica.npz"), "--gain", "1=2",
         "--out", o("walk_ic1x2.npz"), "--force"],
        ["render", o("walk_ic1x2.npz"), "--out", o("walk_ic1x2.mp4"), "--azimuth", "60",
         "--elevation", "10", "--follow", "--width", "480", "--height", "360", "--force"],
    ]  # fmt: skip


def _real_footage_steps(o: _Out) -> list[list[str]]:
    """Real footage: landmarks, camera, keyframes and motion of the bundled Pose2Sim cut."""
    return [
        # 6. real footage: a person in a lab, one calibrated camera (Pose2Sim, a half-size
        # cut), from landmarks to keyframes to motion, drawn over the video
        ["landmarks", str(VIDEO), "--out", o("real_landmarks.npz"), "--force"],
        ["camera", "--from", str(CALIB), "--name", "cam01", "--scale", "0.5", "--video",
         str(VIDEO), "--out", o("real_camera.json"), "--force"],
        ["keyframes", str(VIDEO), "--landmarks", o("real_landmarks.npz"), "--camera",
         o("real_camera.json"), "--auto", "5", "--height", "floor", "--out",
         o("real_keyframes.json"), "--force"],
        ["estimate", str(VIDEO), "--keyframes", o("real_keyframes.json"), "--camera",
         o("real_camera.json"), "--landmarks", o("real_landmarks.npz"), "--scale", "0.5",
         "--out", o("real_estimate.npz"), "--quiet", "--force"],
        ["render", o("real_estimate.npz"), "--out", o("real_overlay.mp4"), "--camera",
         o("real_camera.json"), "--overlay", str(VIDEO), "--alpha", "0.5", "--fast", "--force"],
        ["ica", "fit", o("real_estimate.npz"), "--out", o("real_ica.npz"), "--force"],
    ]  # fmt: skip


def run_demo(out: Path) -> None:
    """Run every demo step, writing under ``out`` (created if needed)."""
    if not DATA.is_dir():
        raise HitogataError(f"demo data not found at {DATA}; run the demo from a clone of the repo")
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    first = demo_steps(out)
    for argv in first:
        run_verb(argv)
    from ica.model import MotionICA

    m = MotionICA.load(out / "walk_ica.npz").n_components
    for argv in demo_steps(out, m)[len(first) :]:
        run_verb(argv)
    from hitogata.demo_figures import torque_figure

    torque_figure(out / "walk.npz", out / "torques.png")
    print(f"\nwrote {out / 'torques.png'}")
    from hitogata.demo_figures import video_still

    video_still(out / "real_overlay.mp4", out / "real_overlay.png", frame=15)
    print(f"wrote {out / 'real_overlay.png'}")
    print(f"\ndemo finished in {time.perf_counter() - start:.0f} s; outputs in {out}/")
