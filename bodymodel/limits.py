"""The bounds every input is checked against, and the memory one job may ask for.

One table, so that the command line, the file readers and the values all refuse the
same things with the same words:

- frame rates: 0.1 to 10,000 fps for an option; a motion file may hold up to
  100,000 fps (a frame time of 10 microseconds);
- image sizes: 16 to 8192 pixels a side;
- seeds: 0 to 2**32 - 1 (what numpy's and scikit-learn's generators take);
- hinge angles: finite and within four turns (8 pi rad) of zero;
- root positions: finite and within 10 km of the world origin;
- memory: a job that would hold more than ``HITOGATA_MAX_GB`` gigabytes (default 4)
  of working arrays is refused before it allocates them, with the figure.
"""

from __future__ import annotations

import math
import os

from bodymodel.errors import InputError
from bodymodel.skeleton import NQ

FPS_OPTION = (0.1, 10_000.0)
"""Frame rates (fps) an option may ask for."""
FPS_MOTION = (0.1, 100_000.0)
"""Frame rates (fps) a motion may have: frame times of 10 s down to 10 microseconds."""
IMAGE_SIZE = (16, 8192)
"""Pixels along one side of an image, inclusive."""
SEED = (0, 2**32 - 1)
"""Random seeds, inclusive."""
HINGE_LIMIT_RAD = 8.0 * math.pi
"""Largest magnitude of a hinge angle (rad): four turns."""
ROOT_LIMIT_M = 10_000.0
"""Largest distance of the root from the world origin along an axis (m)."""
DEFAULT_MAX_GB = 4.0
"""Working memory one job may ask for (GB) unless ``HITOGATA_MAX_GB`` says otherwise."""
MAX_GB_VARIABLE = "HITOGATA_MAX_GB"


def max_job_bytes() -> float:
    """The bytes one job may allocate: ``HITOGATA_MAX_GB`` (GB, 1e9 bytes) or 4 GB."""
    text = os.environ.get(MAX_GB_VARIABLE)
    if text is None:
        return DEFAULT_MAX_GB * 1e9
    try:
        gb = float(text)
    except ValueError:
        gb = math.nan
    if not (math.isfinite(gb) and gb > 0):
        raise InputError(f"{MAX_GB_VARIABLE} must be a positive number of GB, got {text!r}")
    return gb * 1e9


def check_allocation(n_bytes: float, what: str) -> None:
    """Refuse a job before it allocates ``n_bytes`` of working memory beyond the bound.

    Args:
        n_bytes: the bytes the job's arrays would take.
        what: what they hold, for the message ("a storyboard").

    Raises:
        InputError: naming the size, the bound and how to raise it.
    """
    limit = max_job_bytes()
    if not n_bytes <= limit:
        raise InputError(
            f"{what} is {n_bytes / 1e9:.3g} GB of working memory, more than the "
            f"{limit / 1e9:g} GB one job may use (set {MAX_GB_VARIABLE} to allow more)"
        )


MOTION_BYTES_PER_FRAME = NQ * 8 * 8
"""Working bytes per frame of a motion job: qpos (NQ float64) and about seven copies
(velocities, accelerations, splines, signals, the output)."""


def check_motion_frames(n_frames: float, what: str) -> None:
    """Refuse a motion of ``n_frames`` frames whose working arrays exceed the bound.

    ``what`` names it for the message, for example "a storyboard".
    """
    check_allocation(float(n_frames) * MOTION_BYTES_PER_FRAME, f"{what} ({n_frames:.0f} frames)")


def check_fps(fps: float, what: str = "fps", bounds: tuple[float, float] = FPS_MOTION) -> float:
    """``fps`` as a float when it is finite and within ``bounds``, else InputError."""
    lo, hi = bounds
    try:
        value = float(fps)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a number of frames per second, got {fps!r}") from None
    if not (math.isfinite(value) and lo <= value <= hi):
        raise InputError(f"{what} must be between {lo:g} and {hi:g} fps, got {value:g}")
    return value


def check_image_size(width: int, height: int, what: str = "the image") -> None:
    """Refuse an image size outside :data:`IMAGE_SIZE` on either side."""
    lo, hi = IMAGE_SIZE
    if not (lo <= width <= hi and lo <= height <= hi):
        raise InputError(f"{what} must be {lo} to {hi} pixels a side, got {width}x{height}")
