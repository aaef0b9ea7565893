"""Gough-Stewart platform, the Tsai benchmark (spec 02): the book's closed forms (eqs 15-42), control
coordinates and the eq-65 model for redundant sensors, the eq-67 helix, the inverse-dynamics validation
and the Extended-CTC Monte Carlo study (Figs. 10-11)."""

from . import ectc_native  # noqa: E402,F401  (registers this package's C++ and the compiled extended-CTC law)
