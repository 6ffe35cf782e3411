"""Read-only array copies: how every value type here keeps its arrays immutable."""

from __future__ import annotations

from typing import Any

import numpy as np


def readonly(a: Any, dtype: Any = np.float64) -> np.ndarray:
    """A read-only copy of ``a`` as ``dtype`` (pass ``dtype=None`` to keep it)."""
    out = np.array(a, dtype=dtype, copy=True)
    out.setflags(write=False)
    return out
