"""The registry of compiled control laws: the C++ form of a controller class's law, bound to a
controller object's own arrays.

A compiled law is the same sequence of operations as the controller's Python `_compute`, on the same
state: it reads the gains from the controller and updates the controller's numpy arrays in place, so
`signals()`, `reset()` and logging work unchanged. One call registers one, from the core (PD, L1 here,
laws.cpp) or from a case package (its own extension module):

    register(ControllerClass, make, model=ModelClass, extension=EXT, honours=("extra_sensors",))

`make(mod, controller, run)` builds the law (a `mod.Law`, `mod` the loaded module of `extension`, the
core one by default) from the controller's public parameters and state (`params`, its gains,
`signals(copy=False)`, `output`, `model`), never its private attributes; `run` is the `Run` it is built
for (robot, reference, options), None outside a simulation. It raises `Unsupported` when it cannot
reproduce this run (the engine then runs the Python law). `model`: the law applies only to a
controller whose model is an instance of it (None: any). `honours`: the SimulationOptions fields the
whole compiled loop refuses (simulation/engines.py WHOLE_LOOP) that this law reproduces itself
("extra_sensors": it reads them from the plant state; "project": the closure projection after each
period, compiled in the plant step). The table is keyed by exact controller class: a subclass
computes something else (pd_gravity adds a term to pd) and runs its Python law.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .. import native
from ..controllers.pd import PD
from ..controllers.l1 import ExtendedL1, L1Adaptive
from ..errors import InputError, ParallelDynError

HONOURABLE = ("extra_sensors", "project")  # the whole-loop refusals a law may lift (see the docstring)


class Unsupported(ParallelDynError):
    """A compiled law cannot reproduce this run (the message says why); its Python law runs."""


@dataclass(frozen=True)
class Run:
    """What a law is built for: the plant robot, the sampled reference, the SimulationOptions."""

    robot: object
    ref: object
    options: object


@dataclass(frozen=True)
class CompiledLaw:
    """One registration (see the module docstring)."""

    controller: type
    make: Callable
    model: type | None = None
    extension: object = None  # a native.Extension; None: the core module
    honours: tuple = ()

    def module(self):
        """The loaded module of the law's extension, or None (its reason: `unavailable_reason()`)."""
        return native.load() if self.extension is None else self.extension.load()

    def unavailable_reason(self) -> str | None:
        return native.unavailable_reason() if self.extension is None else self.extension.unavailable_reason()


COMPILED_LAWS: dict[tuple, CompiledLaw] = {}  # (controller class, model class or None) -> its registration


def register(controller_cls: type, make: Callable, *, model: type | None = None, extension=None,
             honours=()) -> CompiledLaw:
    """Register `make(mod, controller, run) -> mod.Law`, the C++ form of `controller_cls`'s law (that class
    exactly; with `model`, for controllers whose model is one); returns the registration."""
    bad = [f for f in honours if f not in HONOURABLE]
    if not isinstance(controller_cls, type) or not callable(make) or bad:
        raise InputError(f"laws.register: a controller class and a callable make(mod, controller, run), honours "
                         f"among {HONOURABLE}; got {controller_cls!r}, {make!r}, honours {tuple(honours)}")
    entry = CompiledLaw(controller_cls, make, model, extension, tuple(honours))
    COMPILED_LAWS[(controller_cls, model)] = entry
    return entry


def registered() -> tuple[CompiledLaw, ...]:
    """Every registration (those of the packages imported so far)."""
    return tuple(COMPILED_LAWS.values())


def entry(controller) -> CompiledLaw | None:
    """The registration that applies to `controller` (its exact class, and its model's class where the
    registration names one), or None."""
    found = None
    for (cls, model), e in COMPILED_LAWS.items():
        if cls is type(controller):
            if model is not None and isinstance(getattr(controller, "model", None), model):
                return e
            if model is None:
                found = e
    return found


def has_compiled_form(controller) -> bool:
    """Whether `controller` has a C++ law here."""
    return entry(controller) is not None


def compiled_law(controller, run: Run | None = None):
    """The C++ law of `controller` on its arrays, with its parameters and state as of now; None when it
    has none or its module (the core's, or its extension's) is unavailable. Raises Unsupported when the
    law cannot reproduce `run`. Build it after `controller.reset()`: a new law starts a run (the L1 law's
    first period initialises r_hat)."""
    e = entry(controller)
    if e is None:
        return None
    m = e.module()
    return None if m is None else e.make(m, controller, run)


def _pd(mod, c: PD, run=None):
    f = np.ascontiguousarray
    return mod.PDLaw(f(c.Kp, float), f(c.Kd, float), c.n_act)


def _l1(mod, c: L1Adaptive, run=None):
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


register(PD, _pd)
register(L1Adaptive, _l1)
register(ExtendedL1, _l1)
