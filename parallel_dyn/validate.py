"""Checks on numeric inputs, shared by the public functions."""
import numpy as np

from .errors import InputError


def vector(x, size, name):
    """Return `x` as a finite float vector of length `size`, or raise InputError naming `name`."""
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or a.shape[0] != size:
        raise InputError(f"{name}: expected a vector of length {size}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = np.flatnonzero(~np.isfinite(a)).tolist()
        raise InputError(f"{name}: non-finite value(s) at index {bad}: {a[bad].tolist()}")
    return a
