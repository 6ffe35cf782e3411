"""Rendering speed: per-frame cost of RGB, depth and link masks, and the video pipeline.

Prints, at 320x240 and 640x480, in one run:

1. milliseconds per frame of ``BodyRenderer.rgb``, ``depth``, ``link_mask`` and
   ``depth_and_mask``, normal and fast (no shadows, reflections, MSAA);
2. frames per second of a bare loop over ``mujoco.Renderer`` (``mj_forward``,
   ``update_scene``, ``render``) on the same model, scene settings, camera and motion as
   the pipeline, of MuJoCo's defaults for this body (4096 shadow map, 1920x1080 buffer),
   and of ``hitogata render``'s pipeline (:func:`hitogata.video.render_motion`: render,
   writer thread, H.264 through ffmpeg), and the ratio pipeline / bare loop, both for
   the per-frame loop alone and for a whole run (renderer creation and ffmpeg included).

Run from the repository root: ``python -m benchmarks.render [--frames 60] [--repeats 3]``.
Each figure is the best of ``repeats`` runs (the least disturbed by other work on the
machine); the bare loop and the pipeline run in turn within each round.
"""

from __future__ import annotations

import os

# The one place a benchmark sets MUJOCO_GL: the bare loop below drives mujoco.Renderer
# itself, not bodymodel.render (which chooses the backend where rendering starts), and
# mujoco reads MUJOCO_GL when it is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

import argparse
import platform
import tempfile
import time
from collections.abc import Callable
from contextlib import ExitStack
from pathlib import Path

import mujoco
import numpy as np

from bodymodel import Motion, get_body
from bodymodel.camera.framing import default_camera
from bodymodel.camera.pinhole import CAMERA_NAME, Camera
from bodymodel.render import BodyRenderer, camera_model
from bodymodel.skeleton import HINGE_NAMES, HINGE_QPOS
from bodymodel.video import PREVIEW, PREVIEW_FAST, H264Writer
from hitogata.video import render_motion, render_to_writer

FAST_OFF = (
    mujoco.mjtRndFlag.mjRND_SHADOW,
    mujoco.mjtRndFlag.mjRND_REFLECTION,
    mujoco.mjtRndFlag.mjRND_SKYBOX,
)


def walk(n_frames: int, fps: float = 30.0) -> Motion:
    """A synthetic walk: the root moves forward, hips, knees and shoulders swing."""
    body = get_body()
    t = np.arange(n_frames) / fps
    q = np.tile(body.standing_qpos(), (n_frames, 1))
    q[:, 0] = 1.0 * t
    w = 2 * np.pi
    for side, phase in (("l", 0.0), ("r", np.pi)):
        q[:, HINGE_QPOS + HINGE_NAMES.index(f"hip_{side}_y")] = 0.4 * np.sin(w * t + phase)
        q[:, HINGE_QPOS + HINGE_NAMES.index(f"knee_{side}_y")] = 0.3 * (1 - np.cos(w * t + phase))
        q[:, HINGE_QPOS + HINGE_NAMES.index(f"shoulder_{side}_y")] = -0.3 * np.sin(w * t + phase)
    return Motion(q, fps)


def best(fn: Callable[[], None], repeats: int) -> float:
    """Smallest wall time (s) of ``repeats`` calls."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def best_interleaved(fns: dict[str, Callable[[], None]], repeats: int) -> dict[str, float]:
    """Smallest wall time (s) of each function over ``repeats`` rounds that call each in
    turn, so that a burst of other work on the machine hits all of them alike."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: min(v) for k, v in times.items()}


def bare_fns(
    model: mujoco.MjModel, camera: Camera, qpos: np.ndarray, fast: bool, stack: ExitStack
) -> dict[str, Callable[[], None]]:
    """The bare loop with ``mujoco.Renderer`` on ``model``: mj_forward, update_scene,
    render per frame (``fast``: shadow, reflection and skybox flags off, as the pipeline's
    fast mode); ``"bare loop"`` on an existing renderer, ``"bare total"`` creating it too.
    """
    model = mujoco.MjModel.__copy__(model)
    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA_NAME)
    camera.apply_to_model(model, cam_id)
    data = mujoco.MjData(model)

    def loop(r: mujoco.Renderer) -> None:
        for q in qpos:
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            r.update_scene(data, camera=CAMERA_NAME)
            if fast:
                for f in FAST_OFF:
                    r.scene.flags[f] = 0
            r.render()

    def total() -> None:
        with mujoco.Renderer(model, camera.height, camera.width) as r:
            loop(r)

    kept = stack.enter_context(mujoco.Renderer(model, camera.height, camera.width))
    loop(kept)  # warm up: the first frames compile shaders
    return {"bare loop": lambda: loop(kept), "bare total": total}


def pipeline_fns(
    renderer: BodyRenderer, motion: Motion, path: Path, fast: bool
) -> dict[str, Callable[[], None]]:
    """``"pipeline loop"``: the per-frame loop of ``hitogata render`` (render, writer thread,
    ffmpeg) on an existing renderer; ``"pipeline total"``: the whole of ``render_motion``."""
    qpos = motion.qpos
    cam = renderer.camera

    def loop() -> None:
        writer = H264Writer(path, cam.size, motion.fps, PREVIEW_FAST if fast else PREVIEW)
        render_to_writer(lambda i, out: renderer.rgb(qpos[i], out=out), len(qpos), cam.size,
                         writer, progress=False)  # fmt: skip

    def total() -> None:
        render_motion(motion, path, cam, fast=fast, force=True, progress=False)

    return {"pipeline loop": loop, "pipeline total": total}


def per_frame_ms(renderer: BodyRenderer, qpos: np.ndarray, repeats: int) -> dict[str, float]:
    out: dict[str, float] = {}
    for name in ("rgb", "depth", "link_mask", "depth_and_mask"):
        fn = getattr(renderer, name)
        fn(qpos[0])

        def run(fn: Callable = fn) -> None:
            for q in qpos:
                fn(q)

        out[name] = 1e3 * best(run, repeats) / len(qpos)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.render",
                                     description=__doc__.splitlines()[0])  # fmt: skip
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    body = get_body()
    motion = walk(args.frames)
    print(f"render benchmark: {args.frames} frames, best of {args.repeats}; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"MUJOCO_GL={os.environ['MUJOCO_GL']}")  # fmt: skip
    sizes = ((320, 240), (640, 480))
    print("\nms per frame (BodyRenderer)")
    print(f"{'size':>9} {'mode':>6} {'rgb':>7} {'depth':>7} {'mask':>7} {'depth+mask':>10}")
    for w, h in sizes:
        cam = default_camera(motion.root_pos, w, h)
        for fast in (False, True):
            with BodyRenderer(body, cam, fast=fast) as r:
                ms = per_frame_ms(r, motion.qpos, args.repeats)
            print(f"{w}x{h:<5} {'fast' if fast else 'normal':>6} {ms['rgb']:7.2f} {ms['depth']:7.2f} "
                  f"{ms['link_mask']:7.2f} {ms['depth_and_mask']:10.2f}")  # fmt: skip

    print("\nframes/s to H.264 MP4: a bare mujoco.Renderer loop against hitogata render's pipeline")
    print("(loop: an existing renderer; total: creating the renderer too, for the pipeline the")
    print(" whole of render_motion, ffmpeg start and finish included)")
    print(f"{'size':>9} {'mode':>6} {'mujoco defaults':>15} {'bare loop':>9} {'pipeline loop':>13} "
          f"{'ratio':>5} {'bare total':>10} {'pipeline total':>14} {'ratio':>5}")  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.mp4"
        for w, h in sizes:
            cam = default_camera(motion.root_pos, w, h)
            for fast in (False, True):
                with ExitStack() as stack:
                    r = stack.enter_context(BodyRenderer(body, cam, fast=fast))
                    # the bare loop runs on the pipeline's own model: same camera, shadow
                    # map, buffer size and MSAA
                    fns = bare_fns(r.model, cam, motion.qpos, fast, stack)
                    fns |= pipeline_fns(r, motion, out, fast)
                    t = best_interleaved(fns, args.repeats)
                fps = {k: len(motion.qpos) / v for k, v in t.items()}
                # MuJoCo's defaults for this body (4096 shadow map, 1920x1080 buffer): slow,
                # so 10 frames once
                if fast:
                    default = float("nan")
                else:
                    with ExitStack() as stack:
                        d = bare_fns(camera_model(body), cam, motion.qpos[:10], False, stack)
                        default = 10 / best_interleaved({"d": d["bare loop"]}, 1)["d"]
                print(f"{w}x{h:<5} {'fast' if fast else 'normal':>6} {default:15.1f} "
                      f"{fps['bare loop']:9.1f} {fps['pipeline loop']:13.1f} "
                      f"{fps['pipeline loop'] / fps['bare loop']:5.2f} {fps['bare total']:10.1f} "
                      f"{fps['pipeline total']:14.1f} "
                      f"{fps['pipeline total'] / fps['bare total']:5.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
