"""The 30-DOF cylinder body: skeleton, anthropometry, MuJoCo model, motions, dynamics.

The names below load on first use, so that ``import bodymodel.errors`` (or
``bodymodel.temporaries``) does not pull in MuJoCo and SciPy.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from bodymodel.anthropometry import BodyParams
    from bodymodel.body import Body, get_body
    from bodymodel.errors import HitogataError, InputError
    from bodymodel.motion import Motion

_HOMES = {
    "Body": "bodymodel.body",
    "BodyParams": "bodymodel.anthropometry",
    "HitogataError": "bodymodel.errors",
    "InputError": "bodymodel.errors",
    "Motion": "bodymodel.motion",
    "get_body": "bodymodel.body",
}

__all__ = ["Body", "BodyParams", "HitogataError", "InputError", "Motion", "get_body"]


def __getattr__(name: str) -> Any:
    if name in _HOMES:
        value = getattr(importlib.import_module(_HOMES[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'bodymodel' has no attribute {name!r}")
