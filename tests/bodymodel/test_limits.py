"""The input bounds (bodymodel.limits), motion value checks and output sets."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bodymodel.errors import InputError
from bodymodel.fileio import OutputSet
from bodymodel.limits import (
    HINGE_LIMIT_RAD,
    MAX_GB_VARIABLE,
    check_allocation,
    check_fps,
    check_motion_frames,
)
from bodymodel.motion import Motion
from bodymodel.skeleton import HINGE_QPOS, NQ


def _still(frames: int = 4) -> np.ndarray:
    q = np.zeros((frames, NQ))
    q[:, 2] = 0.93
    q[:, 3] = 1.0
    return q


def test_allocation_bound_names_the_size(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(MAX_GB_VARIABLE, raising=False)
    check_allocation(3.9e9, "a job")  # under the default 4 GB
    with pytest.raises(InputError, match=r"a storyboard \(100000001 frames\) is 237 GB .* 4 GB"):
        check_motion_frames(1e8 + 1, "a storyboard")
    monkeypatch.setenv(MAX_GB_VARIABLE, "300")
    check_motion_frames(1e8 + 1, "a storyboard")
    monkeypatch.setenv(MAX_GB_VARIABLE, "lots")
    with pytest.raises(InputError, match=MAX_GB_VARIABLE):
        check_allocation(1.0, "a job")


@pytest.mark.parametrize("fps", [0.0, -1.0, 0.05, 1e5 + 1, 1e300, math.inf, math.nan])
def test_motion_rates_outside_bounds_are_refused(fps: float) -> None:
    with pytest.raises(InputError, match="frame rate"):
        Motion(_still(), fps)
    with pytest.raises(InputError):
        check_fps(fps)


def test_motion_hinges_and_root_within_bounds() -> None:
    q = _still()
    q[2, HINGE_QPOS + 5] = HINGE_LIMIT_RAD * 0.99
    assert Motion(q, 30.0).n_frames == 4  # within four turns
    q[2, HINGE_QPOS + 5] = 1e300
    with pytest.raises(InputError, match=r"at frame 2 is 1e\+300 rad, more than four turns"):
        Motion(q, 30.0)
    q = _still()
    q[1, 0] = 2e4
    with pytest.raises(InputError, match="root at frame 1 is 2e\\+04 m"):
        Motion(q, 30.0)
    with pytest.raises(InputError, match="must be numbers"):
        Motion(np.full((2, NQ), "x"), 30.0)


def test_resampling_past_the_memory_bound_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    m = Motion(_still(31), 30.0)  # one second
    monkeypatch.setenv(MAX_GB_VARIABLE, "0.01")  # 10 MB
    assert m.resample(1000.0).n_frames == 1001  # 2.4 MB of working arrays
    with pytest.raises(InputError, match=r"at 10000 fps \(10001 frames\) is 0.0237 GB"):
        m.resample(10_000.0)


def test_output_set_refuses_before_and_publishes_together(tmp_path: Path) -> None:
    a, b = tmp_path / "a.npz", tmp_path / "b.json"
    b.write_text("old")
    with pytest.raises(InputError, match=r"b\.json exists; pass --force"):
        OutputSet([a, b], force=False)
    outputs = OutputSet([a, b], force=True)
    with pytest.raises(RuntimeError), outputs:
        outputs.path(a).write_text("new a")
        outputs.path(b).write_text("new b")
        raise RuntimeError("the job failed")
    assert not a.exists() and b.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.json"]  # no temporary left
    with outputs:
        outputs.path(a).write_text("new a")
        outputs.path(b).write_text("new b")
        assert not a.exists()  # nothing is published before the block ends
    assert a.read_text() == "new a" and b.read_text() == "new b"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz", "b.json"]


def test_output_set_folder(tmp_path: Path) -> None:
    out = tmp_path / "synth"
    names = ("video.mp4", "truth.npz")
    outputs = OutputSet([], False, folders={out: names})
    with outputs:
        stage = outputs.folder(out)
        for n in names:
            (stage / n).write_text(n)
        assert not out.exists()
    assert sorted(p.name for p in out.iterdir()) == list(sorted(names))
    with pytest.raises(InputError, match=r"truth\.npz exist"):
        OutputSet([], False, folders={out: names})
    (out / "truth.npz").unlink()
    (out / "video.mp4").unlink()
    (out / "video.mp4").write_text("keep")
    outputs = OutputSet([], True, folders={out: names})
    with pytest.raises(KeyboardInterrupt), outputs:
        (outputs.folder(out) / "truth.npz").write_text("x")
        raise KeyboardInterrupt
    assert [p.name for p in out.iterdir()] == ["video.mp4"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["synth"]
