"""Video files out: H.264 MP4, animated GIF or a folder of PNGs, each written atomically.

Every writer takes (H, W, 3) uint8 RGB frames one at a time and writes under a temporary
name beside the target, renamed onto it by ``close``; ``abort`` (or a failure) leaves
nothing under the requested name. H.264 goes through imageio-ffmpeg (ffmpeg in its own
process, fed through a pipe) in one of two configurations: :data:`NEAR_LOSSLESS` for the
synthetic test videos the estimator reads, :data:`PREVIEW` for ``hitogata render``.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path

import imageio_ffmpeg
import numpy as np

from bodymodel.errors import HitogataError, InputError
from bodymodel.fileio import atomic_path, check_name, check_output_path
from bodymodel.temporaries import (
    add_cleanup,
    discard,
    drop_cleanup,
    publish,
    signals_held,
    temp_file,
    temp_folder,
)

VIDEO_SUFFIXES = (".mp4", ".gif")
PNG_PATTERN = "frame_{:05d}.png"


@dataclass(frozen=True)
class H264:
    """One H.264 (libx264) configuration: what imageio-ffmpeg is asked for.

    Attributes:
        pix_fmt: ffmpeg's output pixel format (``yuv444p``: full-resolution colour;
            ``yuv420p``: what every player reads, even sizes only).
        macro_block_size: imageio-ffmpeg pads the frame size up to a multiple of this
            (1: never).
        quality: imageio-ffmpeg's quality 1-10 (10 best), sent as x264
            ``-crf int(51 * (1 - quality / 10))`` (5 is CRF 25, 6 is CRF 20).
        crf: an x264 CRF given after quality's, so the one x264 uses; ``None``: none.
        preset: x264 preset (encoding speed against file size).
        faststart: move the MP4 index to the front (``-movflags +faststart``), so that a
            browser can start playing before the file is loaded.
    """

    pix_fmt: str
    macro_block_size: int
    quality: float = 5.0
    crf: int | None = None
    preset: str = "medium"
    faststart: bool = False

    def output_params(self) -> list[str]:
        """ffmpeg output arguments beyond imageio-ffmpeg's own."""
        out = [] if self.crf is None else ["-crf", str(self.crf)]
        out += ["-preset", self.preset]
        if self.faststart:
            out += ["-movflags", "+faststart"]
        return out


NEAR_LOSSLESS = H264(pix_fmt="yuv444p", macro_block_size=1, crf=12, preset="fast")
"""Synthetic test videos: CRF 12 in full-resolution colour, any frame size."""
PREVIEW = H264(pix_fmt="yuv420p", macro_block_size=2, quality=6.0, preset="veryfast",
               faststart=True)  # fmt: skip
"""``hitogata render``: CRF 20 (visually clean at half the size of CRF 15), yuv420p."""
PREVIEW_FAST = replace(PREVIEW, preset="ultrafast")
"""``hitogata render --fast``: encodes fast enough to keep up with the renderer on two
cores, at about three times the file size."""


class FrameWriter:
    """Writes (H, W, 3) uint8 RGB frames to one output; ``close`` completes it."""

    def write(self, frame: np.ndarray) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError

    def abort(self) -> None:
        """Stop without completing the output (the temporary output is removed)."""
        self.close()


class H264Writer(FrameWriter):
    """H.264 MP4 through imageio-ffmpeg.

    Args:
        path: the final path, ``.mp4`` (written as a temporary file beside it with the
            same suffix, which picks ffmpeg's container).
        size: ``(width, height)`` in pixels (even for yuv420p).
        fps: frame rate (frames/s).
        settings: the encoder configuration.
    """

    def __init__(
        self, path: str | os.PathLike, size: tuple[int, int], fps: float, settings: H264 = PREVIEW
    ) -> None:
        self.path = Path(path)
        self.settings = settings
        self._tmp = temp_file(self.path)
        try:
            # start ffmpeg and list it for cleanup with no signal in between
            with signals_held():
                self._gen = imageio_ffmpeg.write_frames(
                    str(self._tmp),
                    size,
                    fps=fps,
                    codec="libx264",
                    pix_fmt_out=settings.pix_fmt,
                    quality=settings.quality,
                    macro_block_size=settings.macro_block_size,
                    ffmpeg_log_level="error",
                    output_params=settings.output_params(),
                )
                add_cleanup(self, self._stop)
                self._gen.send(None)
        except BaseException:
            self.abort()
            raise

    def write(self, frame: np.ndarray) -> None:
        try:
            self._gen.send(np.ascontiguousarray(frame))
        except OSError as exc:  # ffmpeg stopped: a full disk, a rate it refuses
            raise self._failure("stopped while writing", exc) from None

    def close(self) -> None:
        try:
            try:
                self._gen.close()
            except OSError as exc:
                raise self._failure("failed to finish", exc) from None
            publish(self._tmp, self.path)
        finally:
            self.abort()

    def _failure(self, what: str, exc: OSError) -> HitogataError:
        """One line saying what ffmpeg did, with the end of its own message."""
        detail = " ".join(str(exc).split())[-200:]
        return HitogataError(f"ffmpeg {what} {self.path}: {detail}")

    def _stop(self) -> None:
        """End ffmpeg, whatever state it is in (without imageio-ffmpeg's warning that
        an aborted video has no frames)."""
        gen = getattr(self, "_gen", None)
        if gen is not None:
            log = logging.getLogger("imageio_ffmpeg")
            quiet, log.disabled = log.disabled, True
            try:
                with contextlib.suppress(OSError, ValueError, RuntimeError):
                    gen.close()
            finally:
                log.disabled = quiet

    def abort(self) -> None:
        with signals_held():
            try:
                self._stop()
            finally:
                drop_cleanup(self)
                discard(self._tmp)


class GifWriter(FrameWriter):
    """Animated GIF (Pillow through imageio), looping; frames are kept until ``close``."""

    def __init__(self, path: str | os.PathLike, fps: float) -> None:
        self.path = Path(path)
        self.fps = fps
        self._frames: list[np.ndarray] = []

    def write(self, frame: np.ndarray) -> None:
        self._frames.append(np.array(frame, copy=True))

    def close(self) -> None:
        import imageio.v3 as iio

        with atomic_path(self.path) as tmp:
            # GIF delays are whole centiseconds; Pillow rounds the duration in ms
            iio.imwrite(tmp, np.stack(self._frames), extension=".gif",
                        duration=1000.0 / self.fps, loop=0)  # fmt: skip
        self._frames = []

    def abort(self) -> None:
        self._frames = []


class PngDirWriter(FrameWriter):
    """One PNG per frame, ``frame_00000.png`` ..., in a folder (created if missing).

    The frames go to a temporary folder beside it; ``close`` replaces the folder's old
    ``frame_*.png`` with them.
    """

    def __init__(self, folder: str | os.PathLike) -> None:
        self.folder = Path(folder)
        self._tmp = temp_folder(self.folder)
        self._n = 0

    def write(self, frame: np.ndarray) -> None:
        import cv2

        name = str(self._tmp / PNG_PATTERN.format(self._n))
        # fast zlib level: PNG frames are intermediate files, and speed is what matters
        if not cv2.imwrite(name, frame[..., ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 1]):
            raise OSError(f"could not write {name}")
        self._n += 1

    def close(self) -> None:
        with signals_held():
            try:
                if not self.folder.exists():
                    publish(self._tmp, self.folder)
                    return
                for old in self.folder.glob("frame_*.png"):
                    old.unlink()
                for f in sorted(self._tmp.iterdir()):
                    os.replace(f, self.folder / f.name)
            finally:
                discard(self._tmp)

    def abort(self) -> None:
        discard(self._tmp)


def output_kind(path: str | os.PathLike) -> str:
    """``"mp4"``, ``"gif"`` or ``"png"`` (a folder: a path ending in ``/`` or an existing folder).

    Raises:
        InputError: for another extension.
    """
    s = str(path)
    p = Path(s)
    check_name(p)
    if s.endswith(("/", os.sep)) or p.is_dir():
        return "png"
    ext = p.suffix.lower()
    if ext in VIDEO_SUFFIXES:
        return ext[1:]
    raise InputError(
        f"unknown output extension {ext or '(none)'!r} for {p}; use .mp4, .gif or a folder "
        "ending in / (PNG frames)"
    )


def open_writer(
    path: str | os.PathLike, size: tuple[int, int], fps: float, fast: bool = False
) -> FrameWriter:
    """A writer for ``path`` by its kind (see :func:`output_kind`); MP4 is
    :data:`PREVIEW`, or :data:`PREVIEW_FAST` when ``fast``."""
    kind = output_kind(path)
    if kind == "mp4":
        return H264Writer(path, size, fps, PREVIEW_FAST if fast else PREVIEW)
    if kind == "gif":
        return GifWriter(path, fps)
    return PngDirWriter(path)


def write_video(
    path: str | os.PathLike, frames: Iterable[np.ndarray], fps: float,
    settings: H264 = NEAR_LOSSLESS,
) -> None:  # fmt: skip
    """Write (H, W, 3) uint8 RGB frames as an H.264 MP4 (default :data:`NEAR_LOSSLESS`),
    its size that of the first frame; no frames: an empty file.

    Raises:
        InputError: when the output folder is missing or read-only.
    """
    check_output_path(path)
    writer: H264Writer | None = None
    try:
        for rgb in frames:
            if writer is None:
                h, w = rgb.shape[:2]
                writer = H264Writer(path, (w, h), fps, settings)
            writer.write(rgb)
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    if writer is None:
        with atomic_path(path):
            pass
        return
    writer.close()
