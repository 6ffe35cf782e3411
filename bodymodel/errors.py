"""The one root exception of hitogata.

Every error a user can cause (a missing file, an unknown joint name, a NaN in a motion,
a keyframe outside the video) is raised as :class:`HitogataError` or a subclass; the
command line turns it into one line on stderr and exit code 2.
"""

from __future__ import annotations


class HitogataError(Exception):
    """Root of every error hitogata raises on purpose."""


class InputError(HitogataError):
    """A file, argument or value given by the user is invalid."""
