"""``hitogata view``: the playback clock, no-display errors, and the viewer under Xvfb."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from benchmarks.fuzz.runner import xvfb
from bodymodel.body import get_body
from bodymodel.formats.motion_files import save_motion
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_NAMES, HINGE_QPOS
from hitogata.viewer import (
    KEY_EQUAL,
    KEY_HOME,
    KEY_KP_SUBTRACT,
    KEY_LEFT,
    KEY_RIGHT,
    KEY_SPACE,
    Playback,
)


def _motion(n_frames: int) -> Motion:
    body = get_body()
    t = np.arange(n_frames) / 30.0
    q = np.tile(body.standing_qpos(), (n_frames, 1))
    q[:, 0] = 0.5 * t
    for side, phase in (("l", 0.0), ("r", np.pi)):
        q[:, HINGE_QPOS + HINGE_NAMES.index(f"hip_{side}_y")] = 0.6 * np.sin(2 * np.pi * t + phase)
        q[:, HINGE_QPOS + HINGE_NAMES.index(f"shoulder_{side}_y")] = -0.6 * np.sin(
            2 * np.pi * t + phase
        )
    return Motion(q, 30.0)


def test_playback_clock_and_keys() -> None:
    p = Playback(n_frames=10, fps=10.0)
    p.advance(0.35)
    assert p.frame == 3
    p.key(KEY_SPACE)
    p.advance(1.0)
    assert p.paused and p.frame == 3
    p.key(KEY_RIGHT)
    p.key(KEY_RIGHT)
    assert p.frame == 5
    p.key(KEY_LEFT)
    assert p.frame == 4
    p.key(KEY_HOME)
    assert p.frame == 0 and p.paused
    p.key(KEY_EQUAL)
    assert p.speed == 2.0
    p.key(KEY_KP_SUBTRACT)
    p.key(KEY_KP_SUBTRACT)
    assert p.speed == 0.5
    p.key(KEY_SPACE)
    p.advance(0.41)  # at half speed: 0.205 s of motion
    assert p.frame == 2
    # without loop it stops on the last frame; space then plays from the start
    p.advance(100.0)
    assert p.frame == 9 and p.paused
    p.key(KEY_SPACE)
    assert p.frame == 0 and not p.paused
    # with loop it wraps
    q = Playback(n_frames=10, fps=10.0, loop=True)
    q.advance(1.25)
    assert q.frame == 2
    p.key(999)  # other keys are ignored
    assert [e[0] for e in p.events][:3] == ["pause", "right", "right"]


def test_no_display_is_one_line_exit_2(tmp_path) -> None:
    save_motion(tmp_path / "m.npz", _motion(10))
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, "-m", "hitogata", "view", str(tmp_path / "m.npz")],
                          capture_output=True, text=True, env=env, timeout=120)  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "no display" in proc.stderr


def _screenshot(display: str, path: Path) -> np.ndarray:
    """The whole X screen, grabbed with the ffmpeg that imageio-ffmpeg ships (x11grab)."""
    import imageio.v3 as iio
    import imageio_ffmpeg

    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-loglevel", "error", "-y", "-f", "x11grab",
                    "-video_size", "1024x768", "-i", display, "-frames:v", "1", str(path)],
                   check=True, timeout=30)  # fmt: skip
    return iio.imread(path)[..., :3]


def _xdotool(display: str, *args: str) -> str:
    env = dict(os.environ, DISPLAY=display)
    return subprocess.run(["xdotool", *args], capture_output=True, text=True, env=env,
                          timeout=10).stdout.strip()  # fmt: skip


@pytest.mark.skipif(shutil.which("Xvfb") is None,
                    reason="Xvfb is not on PATH (apt-get install xvfb); the viewer needs a display")  # fmt: skip
@pytest.mark.skipif(shutil.which("xdotool") is None,
                    reason="xdotool is not on PATH (apt-get install xdotool); needed to send keys")  # fmt: skip
def test_viewer_under_xvfb_plays_and_keys_change_the_frame(tmp_path) -> None:
    save_motion(tmp_path / "m.npz", _motion(300))
    record = tmp_path / "frames.json"
    with xvfb() as display:
        if display is None:
            pytest.fail("Xvfb did not report a display number")
        viewer = None
        try:
            env = dict(os.environ, DISPLAY=display)
            viewer = subprocess.Popen(
                [sys.executable, "-m", "hitogata", "view", str(tmp_path / "m.npz"), "--loop",
                 "--exit-after", "9", "--frames-to-file", str(record)],
                env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            )  # fmt: skip
            window = ""
            deadline = time.monotonic() + 60
            while not window and time.monotonic() < deadline and viewer.poll() is None:
                window = _xdotool(display, "search", "--name", "MuJoCo").split("\n")[0]
                time.sleep(0.3)
            assert window, f"no viewer window: {viewer.stderr.read() if viewer.poll() else ''}"
            # let it play: wait until the screen has changed twice between grabs (a loaded
            # machine can take seconds to draw the first frames, and the first change can be
            # that first drawing, still at frame 0; a fixed wait then flakes)
            last = _screenshot(display, tmp_path / "w.png").astype(int)
            changes, deadline = 0, time.monotonic() + 30
            while changes < 2 and time.monotonic() < deadline:
                time.sleep(0.5)
                shot = _screenshot(display, tmp_path / "w.png").astype(int)
                changes += int(np.abs(shot - last).any())
                last = shot
            time.sleep(0.5)
            _xdotool(display, "windowfocus", window)
            for key in ("space", "Right", "Right", "Right"):
                _xdotool(display, "key", key)
                time.sleep(0.6)
            shot_a = _screenshot(display, tmp_path / "a.png")
            _xdotool(display, "key", "Home")
            time.sleep(1.0)
            shot_b = _screenshot(display, tmp_path / "b.png")
            _, err = viewer.communicate(timeout=60)
            assert viewer.returncode == 0, err
        finally:
            if viewer is not None and viewer.poll() is None:
                viewer.kill()
    rec = json.loads(record.read_text())
    keys = [(k, f) for _, k, f in rec["keys"]]
    assert [k for k, _ in keys] == ["pause", "right", "right", "right", "home"], keys
    paused_at = keys[0][1]
    assert paused_at > 0  # it played before the pause
    assert [f for _, f in keys] == [paused_at, paused_at + 1, paused_at + 2, paused_at + 3, 0]
    shown = [f for _, f in rec["shown"]]
    assert paused_at + 3 in shown and shown[-1] == 0
    # the screen shows the viewer (not blank), and the keys changed what it shows
    for shot in (shot_a, shot_b):
        assert shot.std() > 20 and len(np.unique(shot.reshape(-1, 3), axis=0)) > 100
    assert np.abs(shot_a.astype(int) - shot_b).sum(-1).astype(bool).mean() > 0.001
