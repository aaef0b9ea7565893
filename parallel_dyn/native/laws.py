"""The C++ forms of control laws (laws.cpp), bound to a controller object's own arrays.

A compiled law is the same sequence of operations as the controller's Python `_compute`, on the same
state: it reads the gains from the controller and updates the controller's numpy arrays in place, so
`signals()`, `reset()` and logging work unchanged. `register(controller class, make)` adds one (a case
package registers its own the same way); `make(mod, controller)` builds the law from the controller's
public parameters and buffers (`signals(copy=False)`, `output`). The table is keyed by exact class: a
subclass computes something else (pd_gravity adds a term to pd) and runs its Python law.
"""
from __future__ import annotations

import numpy as np

from ..controllers.pd import PD
from ..controllers.l1 import ExtendedL1, L1Adaptive


def _pd(mod, c: PD):
    f = np.ascontiguousarray
    return mod.PDLaw(f(c.Kp, float), f(c.Kd, float), c.n_act)


def _l1(mod, c: L1Adaptive):
    p, f = c.params, c.filter
    a = lambda x: np.ascontiguousarray(np.atleast_1d(x), dtype=float)  # noqa: E731  (read-only copies)
    arrays = {"Lambda": a(c.Lambda), "A_m": a(c.A_m), "K": a(c.K), "P": a(c.P),
              "Ad": a(f.Ad), "Bd": a(f.Bd), "Cd": a(f.Cd), "theta_max": a(c.theta_max), "sigma_max": a(c.sigma_max),
              # the state, written in place
              "x": f.x, "theta_hat": c.theta_hat, "sigma_hat": c.sigma_hat, "eta_hat": c.eta_hat, "r": c.r,
              "r_hat": c.r_hat, "r_tilde": c.r_tilde, "gamma_ad": c.gamma_ad, "tau_ff": c.tau_ff,
              "tau": c.output, "r_norm": c.r_norm_array}
    return mod.L1Law(arrays, f.Dd, p.projection == "box", c.gain_dt, float(p.proj_eps), c.running_norm,
                     c.dt, c.feedforward)


COMPILED_LAWS: dict = {}  # controller class -> make(mod, controller) -> mod.Law


def register(controller_cls: type, make):
    """Register `make(mod, controller) -> mod.Law`, the C++ form of `controller_cls`'s law (that class
    exactly); returns `make`."""
    COMPILED_LAWS[controller_cls] = make
    return make


register(PD, _pd)
register(L1Adaptive, _l1)
register(ExtendedL1, _l1)


def has_compiled_form(controller) -> bool:
    """Whether `controller`'s class (exactly) has a C++ law here."""
    return type(controller) in COMPILED_LAWS


def compiled_law(controller, mod):
    """The C++ law of `controller` (a `mod.Law`, `mod` the loaded native module) on its arrays, with its
    parameters and state as of now; None when its class has none. Build it after `controller.reset()`:
    a new law starts a run (the L1 law's first period initialises r_hat)."""
    make = COMPILED_LAWS.get(type(controller))
    return None if make is None else make(mod, controller)
