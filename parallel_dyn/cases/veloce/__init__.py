"""Veloce (spec 01): the book's closed forms (IK, Jacobian, the simplified model, eqs 6-28), the
pick-and-place path, the book's feed-forward, and the L1 vs extended L1 experiment (Table 4)."""
