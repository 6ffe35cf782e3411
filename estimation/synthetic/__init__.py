"""Test material with known answers: textured synthetic videos and procedural motions."""

from estimation.synthetic.procedural import PROCEDURAL, procedural
from estimation.synthetic.synth import (
    LIGHTINGS,
    VIEWS,
    SynthResult,
    framing_camera,
    synthesise,
    synthetic_landmarks,
    synthetic_walk,
    synthetic_world_landmarks,
)

__all__ = [
    "LIGHTINGS",
    "PROCEDURAL",
    "VIEWS",
    "SynthResult",
    "framing_camera",
    "procedural",
    "synthesise",
    "synthetic_landmarks",
    "synthetic_walk",
    "synthetic_world_landmarks",
]
