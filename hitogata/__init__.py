"""hitogata: video of a person to editable 3D motion of a 30-DOF body, on MuJoCo.

The application on top of :mod:`bodymodel`, :mod:`estimation` and :mod:`ica`: the
``hitogata`` command line (:mod:`hitogata.cli`, one verb per module in
:mod:`hitogata.commands`), rendering to video, the viewer, plots and the demo.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
