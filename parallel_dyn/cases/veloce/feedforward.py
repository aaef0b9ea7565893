"""The book's feed-forward for the Veloce: its simplified model along a reference."""
from __future__ import annotations

import numpy as np

from . import analytic as book


def book_feedforward(ref, p=None) -> np.ndarray:
    """The book's simplified Veloce model (spec 01 eq 28, Assumption 2) along a reference with task
    poses `ref.x`, all samples at once (`analytic.simplified_inverse_dynamics`): equal to
    `feedforward(ClosedChainModel(load('veloce_simplified')), ref)` (checked in the tests) and far cheaper."""
    return book.simplified_inverse_dynamics(ref.qa, ref.va, ref.aa, ref.x, book.DEFAULT if p is None else p)


def book_feedforward_by_sample(ref, p=None) -> np.ndarray:
    """`book_feedforward` sample by sample with `analytic.simplified_model` (the path before the stacked
    one, kept for the tests and the bench)."""
    p = book.DEFAULT if p is None else p
    out = np.empty_like(np.asarray(ref.qa, float))
    for k in range(len(out)):
        M, C, G = book.simplified_model(ref.qa[k], ref.va[k], p, X=ref.x[k])
        out[k] = M @ ref.aa[k] + C @ ref.va[k] + G
    return out
