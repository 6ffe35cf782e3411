"""Kinematic playback of a motion in the MuJoCo viewer (``mujoco.viewer.launch_passive``).

Each shown frame is posed with ``mj_forward``; nothing is simulated. Keys (GLFW codes,
handled on the viewer's thread and queued to the playback loop):

- space: pause / play
- right / left arrow: step one frame forward / back (and pause)
- Home: back to the first frame
- ``+`` / ``-`` (and the keypad's): playback speed x2 / /2 (1/16 to 16)
- Tab / Shift+Tab: MuJoCo's side panels (hidden at the start)

The frame number, time and speed are drawn in the top-left corner (``Handle.set_texts``).
"""

from __future__ import annotations

import copy
import json
import math
import os
import queue
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bodymodel.camera.pinhole import CAMERA_NAME, Camera
from bodymodel.errors import InputError
from bodymodel.motion import Motion
from bodymodel.skeleton import ROOT_POS

# GLFW key codes (glfw3.h)
KEY_SPACE = 32
KEY_MINUS = 45
KEY_EQUAL = 61  # "+" is shift + "="
KEY_RIGHT = 262
KEY_LEFT = 263
KEY_HOME = 268
KEY_KP_SUBTRACT = 333
KEY_KP_ADD = 334
SPEED_MIN, SPEED_MAX = 1.0 / 16.0, 16.0


def has_display() -> bool:
    """Whether an X11 or Wayland display is named (GLFW ends the process without one)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


@dataclass
class Playback:
    """The playback clock: which frame to show, advanced by wall time and keys.

    Attributes:
        n_frames: frames in the motion.
        fps: the motion's frame rate (frames/s).
        speed: playback speed factor (1 = real time).
        loop: start again after the last frame (otherwise stop on it).
        paused: whether the clock stands still.
        time_s: motion time shown (s).
    """

    n_frames: int
    fps: float
    speed: float = 1.0
    loop: bool = False
    paused: bool = False
    time_s: float = 0.0
    events: list[tuple[str, int]] = field(default_factory=list)

    @property
    def frame(self) -> int:
        """Index of the frame shown."""
        # the epsilon keeps a frame reached by stepping from rounding down to its neighbour
        return min(self.n_frames - 1, max(0, math.floor(self.time_s * self.fps + 1e-6)))

    def _set_frame(self, f: int) -> None:
        self.time_s = min(max(f, 0), self.n_frames - 1) / self.fps

    def advance(self, dt_s: float) -> None:
        """Move the clock by ``dt_s`` seconds of wall time (nothing when paused)."""
        if self.paused or self.n_frames < 2:
            return
        self.time_s += dt_s * self.speed
        span = self.n_frames / self.fps  # the last frame is shown for one frame period
        if self.time_s >= span:
            if self.loop:
                self.time_s %= span
            else:
                self._set_frame(self.n_frames - 1)
                self.paused = True

    def key(self, keycode: int) -> None:
        """React to a GLFW key code (see the module docstring); other keys are ignored."""
        if keycode == KEY_SPACE:
            if self.paused and self.frame == self.n_frames - 1 and not self.loop:
                self._set_frame(0)  # play again from the start
            self.paused = not self.paused
            name = "pause" if self.paused else "play"
        elif keycode in (KEY_RIGHT, KEY_LEFT):
            self.paused = True
            self._set_frame(self.frame + (1 if keycode == KEY_RIGHT else -1))
            name = "right" if keycode == KEY_RIGHT else "left"
        elif keycode == KEY_HOME:
            self._set_frame(0)
            name = "home"
        elif keycode in (KEY_EQUAL, KEY_KP_ADD):
            self.speed = min(SPEED_MAX, self.speed * 2.0)
            name = "faster"
        elif keycode in (KEY_MINUS, KEY_KP_SUBTRACT):
            self.speed = max(SPEED_MIN, self.speed / 2.0)
            name = "slower"
        else:
            return
        self.events.append((name, self.frame))


def play(
    motion: Motion,
    *,
    speed: float = 1.0,
    loop: bool = False,
    camera: Camera | None = None,
    exit_after_s: float | None = None,
    frames_to_file: str | os.PathLike | None = None,
) -> Playback:
    """Play a motion in the MuJoCo viewer until its window is closed.

    Args:
        motion: the motion.
        speed: initial speed factor.
        loop: loop playback.
        camera: view through this camera (otherwise a camera tracking the pelvis).
        exit_after_s: close the viewer this many seconds after its window opened.
        frames_to_file: write a JSON record of the frames shown and the keys received
            (``{"fps", "n_frames", "shown": [[t_s, frame], ...], "keys": [[t_s, key,
            frame_after], ...]}``, transitions only) when the viewer closes.

    Returns:
        The playback state at the end.

    Raises:
        InputError: without a display, or for a speed that is not positive.
    """
    if not has_display():
        raise InputError(
            "no display: the viewer needs an X11 or Wayland display (DISPLAY / WAYLAND_DISPLAY "
            "unset); use `hitogata render` for a video instead"
        )
    if not (math.isfinite(speed) and speed > 0):
        raise InputError(f"--speed must be positive, got {speed}")
    if frames_to_file is not None:
        from bodymodel.fileio import check_output_path

        check_output_path(frames_to_file)
    import mujoco.viewer

    scene = _Scene.of(motion, camera)
    state = Playback(motion.n_frames, motion.fps, speed=min(max(speed, SPEED_MIN), SPEED_MAX),
                     loop=loop)  # fmt: skip
    keys: queue.SimpleQueue[int] = queue.SimpleQueue()
    record = _Record(time.perf_counter())
    before = set(threading.enumerate())
    # the side panels (Tab / Shift+Tab toggle them) would cover most of a small window
    with mujoco.viewer.launch_passive(scene.model, scene.data, key_callback=keys.put,
                                      show_left_ui=False, show_right_ui=False) as handle:  # fmt: skip
        viewer_threads = [t for t in threading.enumerate() if t not in before]
        scene.aim(handle, camera is not None)
        _run(handle, scene, state, keys, record, exit_after_s)
    # closing only asks the viewer's thread to stop; if the interpreter exits while it
    # still tears its window down, GLFW's atexit terminate crashes the process
    for t in viewer_threads:
        t.join(timeout=10.0)
    if frames_to_file is not None:
        record.save(Path(frames_to_file), motion)
    return state


@dataclass
class _Scene:
    """The viewer's model (the body with the camera ``hitogata_cam``), its data, and the
    motion shown."""

    motion: Motion
    model: Any
    data: Any
    cam_id: int
    pelvis_id: int

    @classmethod
    def of(cls, motion: Motion, camera: Camera | None) -> _Scene:
        import mujoco

        from bodymodel.body import get_body
        from bodymodel.render import camera_model

        body = get_body(motion.body)
        model = copy.copy(camera_model(body))  # deep: camera edits stay ours
        data = mujoco.MjData(model)
        cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA_NAME)
        if camera is not None:
            camera.apply_to_model(model, cam_id)
            # without a sensor size MuJoCo fits the field of view to the window's aspect;
            # with one it would stretch the camera's image into the window
            model.cam_sensorsize[cam_id] = 0.0
        data.qpos[:] = motion.qpos[0]
        mujoco.mj_forward(model, data)
        return cls(motion, model, data, cam_id, body.link_ids["pelvis"])

    def aim(self, handle: Any, fixed: bool) -> None:
        """Look through ``hitogata_cam`` (``fixed``) or track the pelvis from a
        three-quarter front view."""
        import mujoco

        if fixed:
            handle.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
            handle.cam.fixedcamid = self.cam_id
        else:
            handle.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            handle.cam.trackbodyid = self.pelvis_id
            handle.cam.distance = 4.0
            handle.cam.azimuth = 35.0 + 180.0  # MuJoCo's azimuth is where the camera looks
            handle.cam.elevation = -12.0
            handle.cam.lookat[:] = self.motion.qpos[0, ROOT_POS]

    def show(self, handle: Any, f: int, state: Playback) -> None:
        """Pose frame ``f`` and write the frame, time and speed in the corner."""
        import mujoco

        motion = self.motion
        with handle.lock():
            self.data.qpos[:] = motion.qpos[f]
            self.data.qvel[:] = 0.0
            mujoco.mj_forward(self.model, self.data)
        # set_texts takes the viewer's lock itself
        handle.set_texts((None, mujoco.mjtGridPos.mjGRID_TOPLEFT,
                          "frame\ntime\nspeed",
                          f"{f} / {motion.n_frames - 1}\n{f / motion.fps:.3f} s\n"
                          f"{state.speed:g}x{' (paused)' if state.paused else ''}"))  # fmt: skip
        handle.sync()


@dataclass
class _Record:
    """The frames shown and the keys received, in seconds since ``t_start``."""

    t_start: float
    shown: list[tuple[float, int]] = field(default_factory=list)
    keys: list[tuple[float, str, int]] = field(default_factory=list)

    def save(self, path: Path, motion: Motion) -> None:
        from bodymodel.fileio import write_text

        record = {
            "fps": motion.fps,
            "n_frames": motion.n_frames,
            "shown": [[round(t, 4), f] for t, f in self.shown],
            "keys": [[round(t, 4), k, f] for t, k, f in self.keys],
        }
        write_text(path, json.dumps(record) + "\n")


def _run(
    handle: Any,
    scene: _Scene,
    state: Playback,
    keys: queue.SimpleQueue[int],
    record: _Record,
    exit_after_s: float | None,
) -> None:
    """The playback loop at about 60 Hz until the window closes (or ``exit_after_s``)."""
    last = t_open = time.perf_counter()
    period = 1.0 / 60.0
    while handle.is_running():
        now = time.perf_counter()
        state.advance(now - last)
        last = now
        while not keys.empty():
            n_events = len(state.events)
            state.key(keys.get())
            for name, frame in state.events[n_events:]:
                record.keys.append((now - record.t_start, name, frame))
        f = state.frame
        scene.show(handle, f, state)
        if not record.shown or record.shown[-1][1] != f:
            record.shown.append((now - record.t_start, f))
        if exit_after_s is not None and now - t_open >= exit_after_s:
            break
        time.sleep(max(0.0, period - (time.perf_counter() - now)))
