"""The 30-DOF cylinder body: skeleton, anthropometry, MuJoCo model, motions, dynamics."""

from bodymodel.anthropometry import BodyParams
from bodymodel.body import Body, get_body
from bodymodel.errors import HitogataError, InputError
from bodymodel.motion import Motion

__all__ = ["Body", "BodyParams", "HitogataError", "InputError", "Motion", "get_body"]
