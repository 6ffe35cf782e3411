"""Fixtures of the ICA tests: synthetic walk-like motions (no importer needed)."""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from pathlib import Path

import pytest

from bodymodel.motion import Motion


def _load_synthetic() -> Callable[..., Motion]:
    # tests/ has no __init__.py and pytest runs with --import-mode=importlib, so the
    # helper module beside this file is loaded by its path
    path = Path(__file__).resolve().parent / "ica_synthetic.py"
    spec = importlib.util.spec_from_file_location("ica_synthetic", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.synthetic_walk


synthetic_walk = _load_synthetic()


@pytest.fixture(scope="session")
def make_walk() -> Callable[..., Motion]:
    """The generator :func:`ica_synthetic.synthetic_walk`."""
    return synthetic_walk


@pytest.fixture(scope="session")
def walk() -> Motion:
    return synthetic_walk()
