"""hitogata: video of a person to editable 3D motion of a 30-DOF body, on MuJoCo."""

__version__ = "0.1.0"
