"""The book's feed-forward for the Veloce: its simplified model along a reference."""
from __future__ import annotations

import numpy as np

from . import analytic as book


def book_feedforward(ref, p=None) -> np.ndarray:
    """The book's simplified Veloce model (spec 01 eq 28, Assumption 2) along a reference with task
    poses `ref.x`: equal to `feedforward(ClosedChainModel(load('veloce_simplified')), ref)` (checked in
    the tests) and ~10x cheaper."""
    p = book.DEFAULT if p is None else p
    out = np.empty_like(np.asarray(ref.qa, float))
    for k in range(len(out)):
        M, C, G = book.simplified_model(ref.qa[k], ref.va[k], p, X=ref.x[k])
        out[k] = M @ ref.aa[k] + C @ ref.va[k] + G
    return out
