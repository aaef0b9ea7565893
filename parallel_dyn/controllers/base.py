"""Controller interface: measurements, references, the `Controller` base, a registry (the models a
controller is given are in models.py).

Conventions (all controllers):
- Coordinates are the actuated joints `qa` [rad or m], `va` [rad/s or m/s], `aa` [rad/s^2 or m/s^2];
  the output `tau` holds the actuator efforts [N*m or N], one per actuated joint.
- A controller is built once (`create(name, params, n_act, dt, model)`): parameters are validated, gains
  converted to matrices, buffers allocated.  `compute(t, meas, ref)` is then cheap (no scipy, no model
  rebuilding) so that it can run at the 10 kHz control rate of a simulation loop.
- Gains accept a scalar (same on every joint), a per-joint vector (length n_act) or an (n_act, n_act)
  matrix wherever a matrix makes sense; the docstring of each `Params` states units and shapes.
"""
from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..errors import InputError, UnknownNameError
from .models import NominalModel


# --- data passed to a controller --------------------------------------------------------------------

@dataclass
class Measurement:
    """What the controller sees at one sample.

    qa: actuated positions [rad or m] (n_act,); va: actuated velocities [rad/s or m/s] (n_act,);
    extra: optional extra sensors by name (e.g. passive-joint encoders), unused by the built-in laws.
    """

    qa: np.ndarray
    va: np.ndarray
    extra: dict = field(default_factory=dict)


@dataclass
class Reference:
    """Desired motion at one sample, in actuated coordinates (qa, va, aa), optionally in task space.

    x, xd, xdd: task pose/velocity/acceleration in the base frame (same coordinates as the robot's task
    vector); None when the reference was generated in joint space.
    tau_ff: the nominal model's inverse dynamics M0(qa) aa + c0(qa, va) + g0(qa) of this reference [N*m or N],
    when the caller precomputed it (it depends on the reference only); feed-forward laws then use it
    instead of calling the model in the loop.
    """

    qa: np.ndarray
    va: np.ndarray
    aa: np.ndarray
    x: np.ndarray | None = None
    xd: np.ndarray | None = None
    xdd: np.ndarray | None = None
    tau_ff: np.ndarray | None = None  # nominal inverse dynamics of this reference, if precomputed


# --- parameter helpers ----------------------------------------------------------------------------------

def as_matrix(value, n: int, what: str, *, kind: str = "psd") -> np.ndarray:
    """(n, n) matrix from a scalar, a length-n vector (diagonal) or an (n, n) matrix.

    kind: "psd" (symmetric, eigenvalues >= 0), "pd" (symmetric, > 0), "hurwitz" (eigenvalue real parts
    < 0) or "any". `what` names the parameter in error messages.
    """
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected numbers, got {value!r}") from None
    if a.ndim == 0:
        m = float(a) * np.eye(n)
    elif a.shape == (n,):
        m = np.diag(a)
    elif a.shape == (n, n):
        m = a.copy()
    else:
        raise InputError(f"{what}: expected a scalar, a vector of length {n} or an ({n}, {n}) matrix, "
                         f"got shape {a.shape}")
    if not np.all(np.isfinite(m)):
        raise InputError(f"{what}: non-finite entries")
    if kind in ("psd", "pd"):
        if not np.allclose(m, m.T, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(m).max())):
            raise InputError(f"{what}: must be symmetric")
        lo = np.linalg.eigvalsh(m).min()
        if kind == "psd" and lo < 0:
            raise InputError(f"{what}: gains must be >= 0 (smallest eigenvalue {lo:.6g})")
        if kind == "pd" and lo <= 0:
            raise InputError(f"{what}: must be positive definite (smallest eigenvalue {lo:.6g})")
    elif kind == "hurwitz":
        re = np.linalg.eigvals(m).real.max()
        if re >= 0:
            raise InputError(f"{what}: must be Hurwitz (all eigenvalues with negative real part); "
                             f"largest real part {re:.6g}")
    return m


def as_vector(value, n: int, what: str, *, positive: bool = False, nonneg: bool = False) -> np.ndarray:
    """Length-n vector from a scalar or a length-n vector; positive / nonneg require entries > 0 / >= 0."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected numbers, got {value!r}") from None
    if a.ndim == 0:
        a = np.full(n, float(a))
    elif a.shape != (n,):
        raise InputError(f"{what}: expected a scalar or a vector of length {n}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{what}: non-finite entries")
    if positive and np.any(a <= 0):
        raise InputError(f"{what}: must be > 0, got {a.tolist()}")
    if nonneg and np.any(a < 0):
        raise InputError(f"{what}: gains must be >= 0, got {a.tolist()}")
    return a.copy()


def positive_scalar(value, what: str) -> float:
    """A finite float > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected a positive number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise InputError(f"{what}: must be a finite number > 0, got {value!r}")
    return v


def choice(value, options: tuple[str, ...], what: str) -> str:
    """`value` if it is one of `options`."""
    if value not in options:
        raise InputError(f"{what}: must be one of {list(options)}, got {value!r}")
    return value


# --- controller base ------------------------------------------------------------------------------------

class Controller(ABC):
    """Base class: `compute(t, meas, ref) -> tau (n_act,)`, `reset()`, `signals()`.

    Subclasses set `name`, `Params` (a dataclass with `validate(n_act, dt)`), `needs_model`, and
    implement `_setup()` (convert parameters, allocate), `reset()`, `_compute(t, qa, va, ref)` and,
    optionally, `_signals()` (internal signals to log).
    """

    name: ClassVar[str] = ""
    Params: ClassVar[type]
    needs_model: ClassVar[bool] = False

    def __init__(self, params=None, n_act: int = 1, dt: float = 1e-4, model: NominalModel | None = None):
        if isinstance(n_act, bool) or not isinstance(n_act, (int, np.integer)) or n_act < 1:
            raise InputError(f"controller {self.name!r}: n_act must be a positive integer, got {n_act!r}")
        self.n_act = int(n_act)
        self.dt = positive_scalar(dt, f"controller {self.name!r}: dt [s]")
        self.params = self._coerce_params(params)
        try:
            self.params.validate(self.n_act, self.dt)
        except InputError as exc:
            raise InputError(f"controller {self.name!r}: {exc}") from None
        if self.needs_model:
            if model is None:
                raise InputError(f"controller {self.name!r} needs a nominal model "
                                 "(an object with dynamics(qa, va) -> (M, c, g); see FunctionModel)")
            if not isinstance(model, NominalModel):
                raise InputError(f"controller {self.name!r}: model must have a method dynamics(qa, va) "
                                 f"-> (M, c, g); got {type(model).__name__} (wrap functions in FunctionModel)")
        self.model = model
        self._extra: dict = {}  # the current measurement's extra sensors, for _compute
        self._shape = (self.n_act,)
        self._tau = np.zeros(self.n_act)
        self._setup()
        self.reset()

    @classmethod
    def _coerce_params(cls, params):
        if params is None:
            return cls.Params()
        if isinstance(params, cls.Params):
            return dataclasses.replace(params)  # own copy
        if isinstance(params, dict):
            known = [f.name for f in dataclasses.fields(cls.Params)]
            for key in params:
                if key not in known:
                    raise InputError(f"controller {cls.name!r}: unknown parameter {key!r} "
                                     f"(known: {', '.join(known)})")
            return cls.Params(**params)
        raise InputError(f"controller {cls.name!r}: params must be a {cls.Params.__name__}, a dict or "
                         f"None, got {type(params).__name__}")

    # -- to implement --
    def _setup(self) -> None:
        """Convert validated parameters into arrays and allocate buffers (called once)."""

    @abstractmethod
    def reset(self) -> None:
        """Return every internal state (estimates, filters, integrators) to its initial value."""

    @abstractmethod
    def _compute(self, t: float, qa: np.ndarray, va: np.ndarray, ref: Reference) -> np.ndarray:
        """Fill and return self._tau."""

    # -- public --
    def compute(self, t: float, meas: Measurement, ref: Reference) -> np.ndarray:
        """Actuator efforts tau [N*m or N] (a new (n_act,) array) for time t [s]."""
        qa = self._check(meas.qa, "meas.qa")
        va = self._check(meas.va, "meas.va")
        self._check(ref.qa, "ref.qa")
        self._check(ref.va, "ref.va")
        self._check(ref.aa, "ref.aa")
        if ref.tau_ff is not None:
            self._check(ref.tau_ff, "ref.tau_ff")
        if not math.isfinite(t):
            raise InputError(f"controller {self.name!r}: non-finite time t={t!r}")
        self._extra = meas.extra
        return self._compute(t, qa, va, ref).copy()

    def compute_trusted(self, t: float, qa: np.ndarray, va: np.ndarray, ref: Reference,
                        extra: dict | None = None) -> np.ndarray:
        """`compute` without input checks, returning an internal buffer (overwritten by the next call):
        for a caller such as the simulator that already guarantees finite (n_act,) float arrays.
        extra: the measurement's extra sensors (Measurement.extra)."""
        self._extra = {} if extra is None else extra
        return self._compute(t, qa, va, ref)

    def signals(self, copy: bool = True) -> dict[str, np.ndarray]:
        """Internal signals worth logging, by name (empty for static laws): float copies, or with
        copy=False the live buffers, valid until the next compute (the simulator copies them into
        its log at once)."""
        s = self._signals()
        return {k: np.array(v, dtype=float) for k, v in s.items()} if copy else s

    def _signals(self) -> dict[str, np.ndarray]:
        """Name -> current value (arrays; may be internal buffers)."""
        return {}

    @classmethod
    def has_signals(cls) -> bool:
        """Whether this law reports internal signals (overrides `_signals`): a logger can skip the
        call for a static law."""
        return cls._signals is not Controller._signals

    @property
    def output(self) -> np.ndarray:
        """The (n_act,) buffer [N m or N] that `compute_trusted` fills and returns (a compiled form of
        the law writes its efforts here)."""
        return self._tau

    def _check(self, x, what: str) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        if a.shape != self._shape:
            raise InputError(f"controller {self.name!r}: {what} must have shape {self._shape}, got {a.shape}")
        if not math.isfinite(a.sum()) and not np.isfinite(a).all():  # fast path: a finite sum
            raise InputError(f"controller {self.name!r}: {what} has non-finite entries: {a.tolist()}")
        return a

    def _model(self, qa, va):
        """(M, c, g) from the nominal model, checked for shape and finiteness."""
        M, c, g = self.model.dynamics(qa, va)
        n = self.n_act
        M = np.asarray(M, dtype=float)
        c = np.asarray(c, dtype=float)
        g = np.asarray(g, dtype=float)
        if M.shape != (n, n) or c.shape != (n,) or g.shape != (n,):
            raise InputError(f"controller {self.name!r}: nominal model returned shapes M{M.shape}, "
                             f"c{c.shape}, g{g.shape}; expected ({n}, {n}), ({n},), ({n},)")
        if not (np.isfinite(M).all() and np.isfinite(c).all() and np.isfinite(g).all()):
            raise InputError(f"controller {self.name!r}: nominal model returned non-finite values")
        return M, c, g

    def __repr__(self):
        return f"{type(self).__name__}(n_act={self.n_act}, dt={self.dt}, params={self.params})"


# --- registry -------------------------------------------------------------------------------------------

_REGISTRY: dict[str, type[Controller]] = {}


def register(cls: type[Controller]) -> type[Controller]:
    """Class decorator: make `cls` available as `create(cls.name, ...)`."""
    if not cls.name:
        raise ValueError(f"{cls.__name__} has no `name`")
    if cls.name in _REGISTRY and _REGISTRY[cls.name] is not cls:
        raise ValueError(f"controller name {cls.name!r} already registered by {_REGISTRY[cls.name].__name__}")
    _REGISTRY[cls.name] = cls
    return cls


def names() -> list[str]:
    """Registered controller names, sorted."""
    return sorted(_REGISTRY)


def get(name: str) -> type[Controller]:
    """The controller class registered as `name`."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise UnknownNameError(f"unknown controller {name!r}; available: {', '.join(names())}") from None


def create(name: str, params=None, n_act: int = 1, dt: float = 1e-4,
           model: NominalModel | None = None) -> Controller:
    """Build the controller `name` with `params` (dataclass, dict or None = defaults)."""
    return get(name)(params, n_act, dt, model)
