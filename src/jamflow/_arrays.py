"""The one read-only helper: results are handed out as arrays nobody can change by accident.

A :class:`~jamflow.io.network.ContactNetwork`, a pebble game's result and a frame's analysis
result are frozen dataclasses whose arrays are shared with the caller and with cached
properties; a write into one of them would silently change every later answer, so they are
made read-only where they are built.
"""

from __future__ import annotations

import numpy as np


def read_only(a) -> np.ndarray:
    """``a`` as a C-contiguous array that refuses writes (a copy only when ``a`` is not
    contiguous already; a contiguous array is frozen in place)."""
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a
