"""The one check of vector arguments used by the model, the controllers and their nodes."""
from __future__ import annotations

import math

import numpy as np


def finite_vector(value, n: int, name: str, hint: str = "") -> np.ndarray:
    """``value`` as a float array of shape (n,), or ``ValueError`` naming ``name``.

    ``hint`` (e.g. ``"[x, y, z] m"``) says what the n numbers are.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {n} numbers{' ' + hint if hint else ''}, got {value!r}") from None
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},){' ' + hint if hint else ''}, got shape {arr.shape}")
    # math.isfinite over the floats: the same test as np.isfinite, ~5x cheaper on a few numbers
    if not all(map(math.isfinite, arr.tolist())):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr
