"""Another benchmark script loaded as a module, for the figures and cases it defines.

Some scripts here are named like the packages they measure (``estimation.py``), so each
script takes its own folder off the import path; a script that needs a sibling's code
loads it by file instead, under the name ``<name>_benchmark``. Import this module before
taking the folder off the path.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

_HERE = Path(__file__).resolve().parent


@functools.cache
def benchmark(name: str) -> ModuleType:
    """``benchmarks/<name>.py`` as a module (loaded once)."""
    spec = importlib.util.spec_from_file_location(f"{name}_benchmark", _HERE / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # its dataclasses look themselves up there
    spec.loader.exec_module(mod)
    return mod
