"""Motion to independent components and back: whitening, FastICA, editing, interpolation.

The patent's motion components (【0015】-【0023】, docs/method.md): the 30 hinge angles of
one or several motions (and optionally the root's height and tilt) whitened by PCA and
separated by FastICA (:mod:`~ica.model`); component curves edited and turned back into a
motion (:mod:`~ica.editing`); storyboards in-betweened in the component space
(:mod:`~ica.interpolation`, with learned priors from :mod:`~ica.priors`).
"""

from ica.editing import Gain, Offset, Replace, edit_curves, edit_motion, isolate, smooth_window
from ica.groups import GroupVariance, group_variance
from ica.interpolation import MODES, Interpolation, interpolate
from ica.model import MotionICA, component_count
from ica.priors import ComponentPrior, fit_priors
from ica.signals import SignalSpec, qpos_to_signals, signals_to_qpos

__all__ = [
    "MODES",
    "ComponentPrior",
    "Gain",
    "GroupVariance",
    "Interpolation",
    "MotionICA",
    "Offset",
    "Replace",
    "SignalSpec",
    "component_count",
    "edit_curves",
    "edit_motion",
    "fit_priors",
    "group_variance",
    "interpolate",
    "isolate",
    "qpos_to_signals",
    "signals_to_qpos",
    "smooth_window",
]
