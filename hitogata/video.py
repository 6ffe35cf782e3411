"""Video output: MP4 (H.264), GIF or a folder of PNGs, and the render-to-video loop.

Encoding overlaps rendering: the caller's thread renders each frame into one of a few
reused buffers, a writer thread hands full buffers to the encoder (for MP4 an ffmpeg
process, fed through a pipe) and returns them, through two bounded queues. Every output
is written under a temporary name and renamed at the end, so an interrupted run leaves
nothing under the requested name.
"""

from __future__ import annotations

import contextlib
import os
import queue
import shutil
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from bodymodel.camera.pinhole import Camera
from bodymodel.errors import InputError
from bodymodel.fileio import check_output_path, publish
from bodymodel.motion import Motion

VIDEO_SUFFIXES = (".mp4", ".gif")
PNG_PATTERN = "frame_{:05d}.png"


def output_kind(path: str | os.PathLike) -> str:
    """``"mp4"``, ``"gif"`` or ``"png"`` (a folder: a path ending in ``/`` or an existing folder).

    Raises:
        InputError: for another extension.
    """
    s = str(path)
    p = Path(s)
    if s.endswith(("/", os.sep)) or p.is_dir():
        return "png"
    ext = p.suffix.lower()
    if ext in VIDEO_SUFFIXES:
        return ext[1:]
    raise InputError(
        f"unknown output extension {ext or '(none)'!r} for {p}; use .mp4, .gif or a folder "
        "ending in / (PNG frames)"
    )


def check_video_output(path: str | os.PathLike, size: tuple[int, int], force: bool) -> str:
    """Check an output can be written before any rendering starts; returns its kind.

    Args:
        path: ``.mp4``, ``.gif`` or a folder for PNG frames.
        size: ``(width, height)`` in pixels.
        force: whether an existing output may be replaced.

    Raises:
        InputError: unknown extension, missing or read-only folder, an existing output
            without ``force``, an odd size for MP4 (yuv420p needs even sizes).
    """
    kind = output_kind(path)
    p = Path(path)
    if kind == "png":
        # frames go to a temporary folder beside the target, then into it
        check_output_path(p)
        if p.exists() and not p.is_dir():
            raise InputError(f"{p} is a file; PNG frames need a folder")
        if p.is_dir() and not os.access(p, os.W_OK):
            raise InputError(f"output folder {p} cannot be written")
        if p.is_dir() and any(p.glob("frame_*.png")) and not force:
            raise InputError(f"{p} already holds PNG frames; pass --force to overwrite them")
        return kind
    check_output_path(p)
    if p.exists() and not force:
        raise InputError(f"{p} exists; pass --force to overwrite it")
    if kind == "mp4" and (size[0] % 2 or size[1] % 2):
        raise InputError(
            f"H.264 MP4 (yuv420p) needs an even width and height, got {size[0]}x{size[1]}"
        )
    return kind


class FrameWriter:
    """Writes (H, W, 3) uint8 RGB frames to one output; ``close`` completes it."""

    def write(self, frame: np.ndarray) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError

    def abort(self) -> None:
        """Stop without completing the output (the temporary output is removed)."""
        self.close()


class Mp4Writer(FrameWriter):
    """H.264 MP4, yuv420p, through imageio-ffmpeg (ffmpeg runs in its own process).

    Args:
        path: the final ``.mp4`` path (written as a temporary file beside it).
        size: ``(width, height)``, both even.
        fps: frame rate (frames/s).
        quality: imageio-ffmpeg quality 1-10 (10 best); 6 is x264 CRF 20, visually clean
            at half the size of 7 (CRF 15).
        preset: x264 preset (speed against size).
    """

    def __init__(self, path: Path, size: tuple[int, int], fps: float, quality: float = 6.0,
                 preset: str = "veryfast") -> None:  # fmt: skip
        import imageio_ffmpeg

        self.path = Path(path)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{self.path.name}.", suffix=".mp4", dir=self.path.parent
        )
        os.close(fd)
        self._tmp = Path(tmp)
        self._gen = imageio_ffmpeg.write_frames(
            str(self._tmp),
            size,
            fps=fps,
            codec="libx264",
            pix_fmt_out="yuv420p",
            quality=quality,
            macro_block_size=2,
            ffmpeg_log_level="error",
            output_params=["-preset", preset, "-movflags", "+faststart"],
        )
        self._gen.send(None)

    def write(self, frame: np.ndarray) -> None:
        self._gen.send(frame)

    def close(self) -> None:
        try:
            self._gen.close()
            publish(self._tmp, self.path)
        finally:
            self._tmp.unlink(missing_ok=True)

    def abort(self) -> None:
        try:
            self._gen.close()
        finally:
            self._tmp.unlink(missing_ok=True)


class GifWriter(FrameWriter):
    """Animated GIF (Pillow through imageio), looping; frames are kept until ``close``."""

    def __init__(self, path: Path, fps: float) -> None:
        self.path = Path(path)
        self.fps = fps
        self._frames: list[np.ndarray] = []

    def write(self, frame: np.ndarray) -> None:
        self._frames.append(np.array(frame, copy=True))

    def close(self) -> None:
        import imageio.v3 as iio

        from bodymodel.fileio import atomic_path

        with atomic_path(self.path) as tmp:
            # GIF delays are whole centiseconds; Pillow rounds the duration in ms
            iio.imwrite(tmp, np.stack(self._frames), extension=".gif",
                        duration=1000.0 / self.fps, loop=0)  # fmt: skip
        self._frames = []

    def abort(self) -> None:
        self._frames = []


class PngDirWriter(FrameWriter):
    """One PNG per frame, ``frame_00000.png`` ..., in a folder (created if missing)."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        parent = self.folder.resolve().parent
        self._tmp = Path(tempfile.mkdtemp(prefix=f".{self.folder.name}.", dir=parent))
        self._n = 0

    def write(self, frame: np.ndarray) -> None:
        import cv2

        name = str(self._tmp / PNG_PATTERN.format(self._n))
        # fast zlib level: PNG frames are intermediate files, and speed is what matters
        if not cv2.imwrite(name, frame[..., ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 1]):
            raise OSError(f"could not write {name}")
        self._n += 1

    def close(self) -> None:
        try:
            if not self.folder.exists():
                os.replace(self._tmp, self.folder)
                return
            for old in self.folder.glob("frame_*.png"):
                old.unlink()
            for f in sorted(self._tmp.iterdir()):
                os.replace(f, self.folder / f.name)
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)

    def abort(self) -> None:
        shutil.rmtree(self._tmp, ignore_errors=True)


MP4_PRESETS = {False: "veryfast", True: "ultrafast"}
"""x264 preset by ``fast``: a fast (preview) render also encodes fast, at about three
times the file size, so that encoding keeps up with the renderer on two cores."""


def open_writer(
    path: str | os.PathLike, size: tuple[int, int], fps: float, fast: bool = False
) -> FrameWriter:
    """A writer for ``path`` by its kind (see :func:`output_kind`)."""
    kind = output_kind(path)
    if kind == "mp4":
        return Mp4Writer(Path(path), size, fps, preset=MP4_PRESETS[fast])
    if kind == "gif":
        return GifWriter(Path(path), fps)
    return PngDirWriter(Path(path))


@dataclass(frozen=True)
class VideoStats:
    """What a render-to-video run did.

    Attributes:
        frames: frames written.
        seconds: wall time of the whole run (s).
        render_seconds: time spent in the render callback (s).
    """

    frames: int
    seconds: float
    render_seconds: float

    @property
    def fps(self) -> float:
        """Frames written per second of wall time."""
        return self.frames / self.seconds if self.seconds > 0 else float("inf")


def _progress(total: int, enabled: bool | None, desc: str) -> tqdm:
    show = sys.stderr.isatty() if enabled is None else enabled
    return tqdm(total=total, desc=desc, unit="frame", disable=not show, leave=False)


def render_to_writer(
    render: Callable[[int, np.ndarray], None],
    n_frames: int,
    size: tuple[int, int],
    writer: FrameWriter,
    *,
    buffers: int = 4,
    progress: bool | None = None,
    desc: str = "render",
) -> VideoStats:
    """Render frames in this thread while a writer thread encodes them.

    Args:
        render: ``render(i, out)`` fills ``out`` (H, W, 3) uint8 with frame ``i``.
        n_frames: number of frames.
        size: ``(width, height)`` in pixels.
        writer: where the frames go; closed at the end (aborted on an error).
        buffers: frame buffers in flight (the queue bound).
        progress: show a tqdm bar; ``None``: only when stderr is a terminal.
        desc: label of the progress bar.

    Returns:
        Frame count and times.
    """
    w, h = size
    free: queue.Queue[np.ndarray] = queue.Queue()
    full: queue.Queue[np.ndarray | None] = queue.Queue(maxsize=buffers)
    for _ in range(buffers + 1):
        free.put(np.empty((h, w, 3), dtype=np.uint8))
    failure: list[BaseException] = []

    def encode() -> None:
        while True:
            buf = full.get()
            if buf is None:
                return
            try:
                if not failure:
                    writer.write(buf)
            except BaseException as exc:  # re-raised in the rendering thread
                failure.append(exc)
            free.put(buf)

    thread = threading.Thread(target=encode, name="hitogata-encode", daemon=True)
    t0 = time.perf_counter()
    render_s = 0.0
    thread.start()
    ok = False
    try:
        with _progress(n_frames, progress, desc) as bar:
            for i in range(n_frames):
                if failure:
                    break
                buf = free.get()
                t = time.perf_counter()
                render(i, buf)
                render_s += time.perf_counter() - t
                full.put(buf)
                bar.update(1)
        full.put(None)
        thread.join()
        if failure:
            raise failure[0]
        writer.close()
        ok = True
    finally:
        if not ok:
            failure.append(RuntimeError("aborted"))
            if thread.is_alive():
                full.put(None)
                thread.join()
            writer.abort()
    return VideoStats(n_frames, time.perf_counter() - t0, render_s)


@contextlib.contextmanager
def video_frames(path: str | os.PathLike) -> Iterator[tuple[Iterator[np.ndarray], dict]]:
    """Frames of a video file, read by an ffmpeg process.

    Yields:
        ``(frames, meta)``: an iterator of (H, W, 3) uint8 RGB frames and ffmpeg's
        metadata (``size`` as (W, H), ``fps``, ``duration``).

    Raises:
        InputError: when the file is missing or ffmpeg cannot read it.
    """
    import imageio_ffmpeg

    from bodymodel.fileio import require_file

    p = require_file(path)
    gen = imageio_ffmpeg.read_frames(str(p))
    try:
        try:
            meta = gen.__next__()
        except (OSError, RuntimeError, StopIteration) as exc:
            raise InputError(
                f"cannot read video {p}: {str(exc).splitlines()[0] if str(exc) else exc}"
            ) from None
        w, h = meta["size"]

        def frames() -> Iterator[np.ndarray]:
            for raw in gen:
                yield np.frombuffer(raw, dtype=np.uint8).reshape(h, w, 3)

        yield frames(), meta
    finally:
        gen.close()


def count_video_frames(path: str | os.PathLike) -> int:
    """Number of frames in a video (ffmpeg decodes it once).

    Raises:
        InputError: when ffmpeg cannot read it.
    """
    import imageio_ffmpeg

    from bodymodel.fileio import require_file

    p = require_file(path)
    try:
        return int(imageio_ffmpeg.count_frames_and_secs(str(p))[0])
    except (OSError, RuntimeError, ValueError) as exc:
        raise InputError(
            f"cannot read video {p}: {str(exc).splitlines()[0] if str(exc) else exc}"
        ) from None


def render_motion(
    motion: Motion,
    path: str | os.PathLike,
    camera: Camera,
    *,
    follow: bool = False,
    overlay: str | os.PathLike | None = None,
    alpha: float = 0.7,
    fast: bool = False,
    force: bool = False,
    progress: bool | None = None,
) -> VideoStats:
    """Render a motion to ``.mp4``, ``.gif`` or a folder of PNGs.

    Args:
        motion: the motion; one output frame per motion frame, at its fps.
        path: the output (see :func:`output_kind`).
        camera: the camera (at frame 0 when ``follow``).
        follow: move the camera with the pelvis's horizontal path.
        overlay: a video seen from ``camera`` to draw the body over (alpha blended where
            the link mask is set); it needs at least as many frames as the motion.
        alpha: opacity of the body over the overlay video (0-1).
        fast: no shadows, reflections or MSAA.
        force: replace an existing output.
        progress: tqdm bar; ``None``: on a terminal only.

    Raises:
        InputError: unknown extension, unwritable folder, existing output, odd MP4 size,
            an overlay that is unreadable, of another size or too short.
    """
    from bodymodel.body import get_body
    from bodymodel.camera.pinhole import follow_cameras
    from bodymodel.render import BodyRenderer

    size = camera.size
    check_video_output(path, size, force)
    if not 0.0 <= alpha <= 1.0:
        raise InputError(f"--alpha must be within 0..1, got {alpha}")
    body = get_body(motion.body)
    cams = follow_cameras(camera, motion.root_pos) if follow else None
    qpos = motion.qpos
    with contextlib.ExitStack() as stack:
        renderer = stack.enter_context(BodyRenderer(body, camera, fast=fast))
        frames: Iterator[np.ndarray] | None = None
        if overlay is not None:
            n_video = count_video_frames(overlay)
            if n_video < motion.n_frames:
                raise InputError(
                    f"overlay video {overlay} has {n_video} frames, fewer than the motion's "
                    f"{motion.n_frames}"
                )
            frames, meta = stack.enter_context(video_frames(overlay))
            if tuple(meta["size"]) != size:
                raise InputError(
                    f"overlay video {overlay} is {meta['size'][0]}x{meta['size'][1]}, the camera "
                    f"{size[0]}x{size[1]}: give the camera of that video"
                )
        a = np.float32(alpha)

        def render(i: int, out: np.ndarray) -> None:
            if cams is not None:
                renderer.set_camera(cams[i])
            if frames is None:
                renderer.rgb(qpos[i], out=out)
                return
            background = next(frames)
            body_rgb = renderer.rgb(qpos[i])
            on = renderer.link_mask(qpos[i]) >= 0
            np.copyto(out, background)
            out[on] = (a * body_rgb[on] + (1 - a) * background[on] + 0.5).astype(np.uint8)

        writer = open_writer(path, size, motion.fps, fast=fast)
        return render_to_writer(render, motion.n_frames, size, writer, progress=progress)
