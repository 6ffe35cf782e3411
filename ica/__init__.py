"""Motion to independent components and back: whitening, FastICA, editing, interpolation."""

from ica.editing import Gain, Offset, Replace, edit_motion, isolate
from ica.groups import GroupVariance, group_variance
from ica.interpolation import Interpolation, interpolate
from ica.model import MotionICA
from ica.signals import SignalSpec

__all__ = [
    "Gain",
    "GroupVariance",
    "Interpolation",
    "MotionICA",
    "Offset",
    "Replace",
    "SignalSpec",
    "edit_motion",
    "group_variance",
    "interpolate",
    "isolate",
]
