"""Extended computed-torque control (spec 02 §7, eq 66) in control coordinates q_c = [q_a; q_s].

    tau = D (qdd_c,d + Kv ed + Kp e) + C qd_c + G,   e = q_c,d - q_c (angles wrapped), ed = qd_c,d - qd_c

with D (n_a x n_c), C qd_c, G of eq 65 from the nominal model at the measured q_c (which also estimates
the platform pose from the redundant sensors). The references q_c,d, qd_c,d, qdd_c,d come from the task
reference (ref.x, ref.xd, ref.xdd) through the model's IK and maps. A configuration that senses only the
actuated joints (q_c = q_a) is the classical CTC.

The model is a control-coordinate model (`ControlCoordinateModel`): it names the sensor configurations
(`configuration(name)` -> an object with n_c, n_s, names, wrap(e)), gives the references
(`reference(cc, x, xd, xdd)`) and the model at a measured state (`evaluate(cc, qc, vc, x0)` -> D, c, g,
x, xd, residual); the book robot's is in its case package (`parallel_dyn.cases`).

Measurements: meas.qa, meas.va (actuated) and, for configurations with sensed passive joints,
meas.extra["qs"], meas.extra["vs"] (n_s,) in the configuration's order.

Gains (spec 02 §10): tuned for 5 % overshoot and 0.05 s peak time of the decoupled error dynamics
ë + Kv ė + Kp e = 0, see `ctc_gains`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from typing import Protocol, runtime_checkable

from ..errors import InputError
from .base import Controller, Reference, as_matrix, register


@dataclass(frozen=True)
class CTCGains:
    zeta: float  # damping ratio
    wn: float  # natural frequency [rad/s]
    Kp: float  # wn^2 [1/s^2]
    Kv: float  # 2 zeta wn [1/s]


def ctc_gains(overshoot: float = 0.05, peak_time: float = 0.05) -> CTCGains:
    """Gains of ë + Kv ė + Kp e = 0 for a step overshoot M_p (fraction) and peak time t_p [s]:
        zeta = -ln M_p / sqrt(pi^2 + ln^2 M_p),  wn = pi / (t_p sqrt(1 - zeta^2)),
        Kp = wn^2,  Kv = 2 zeta wn.
    5 %, 0.05 s: zeta = 0.6901, wn = 86.82 rad/s, Kp = 7537.6 s^-2, Kv = 119.83 s^-1."""
    try:
        mp, tp = float(overshoot), float(peak_time)
    except (TypeError, ValueError):
        raise InputError(f"ctc_gains: overshoot and peak_time must be numbers, got {overshoot!r}, "
                         f"{peak_time!r}") from None
    if not 0.0 < mp < 1.0:
        raise InputError(f"ctc_gains: overshoot must be a fraction in (0, 1), got {overshoot!r}")
    if not (math.isfinite(tp) and tp > 0):
        raise InputError(f"ctc_gains: peak_time must be > 0 s, got {peak_time!r}")
    ln = math.log(mp)
    zeta = -ln / math.sqrt(math.pi ** 2 + ln ** 2)
    wn = math.pi / (tp * math.sqrt(1.0 - zeta ** 2))
    return CTCGains(zeta, wn, wn * wn, 2.0 * zeta * wn)


_BOOK = ctc_gains(0.05, 0.05)


@runtime_checkable
class ControlCoordinateModel(Protocol):
    """What extended CTC needs of its nominal model (see the module docstring)."""

    def configuration(self, name): ...

    def reference(self, cc, x, xd, xdd): ...

    def evaluate(self, cc, qc, qdc, x0=None): ...


@dataclass
class ExtendedCTCParams:
    """config: the model's sensor configuration (spec 02 Table 2: "1".."4").
    Kp [1/s^2], Kv [1/s]: gains on the n_c control-coordinate errors (scalar, length-n_c vector or
    (n_c, n_c) symmetric PSD matrix); default: 5 % overshoot, 0.05 s peak time (`ctc_gains`)."""

    config: str = "1"
    Kp: object = _BOOK.Kp
    Kv: object = _BOOK.Kv

    def validate(self, n_act: int, dt: float) -> None:
        """(The gains' sizes depend on the model's configuration: checked when the controller is built.)"""
        if not isinstance(self.config, (str, int)):
            raise InputError(f"config must be a configuration name, got {self.config!r}")


@register
class ExtendedCTC(Controller):
    """Extended CTC (eq 66). The model must be a `ControlCoordinateModel` (of the nominal robot). Needs
    the task reference (ref.x, ref.xd, ref.xdd). Signals: x_hat (platform pose from the redundant
    sensors), dkp_residual (|F_c| [m]), e_qc (control-coordinate error)."""

    name = "extended_ctc"
    Params = ExtendedCTCParams
    needs_model = True

    def _setup(self):
        if not isinstance(self.model, ControlCoordinateModel):
            raise InputError(f"controller {self.name!r} needs a ControlCoordinateModel (configuration, reference, "
                             f"evaluate), got {type(self.model).__name__}")
        self.cc = self.model.configuration(self.params.config)  # UnknownNameError for a bad name
        if self.n_act != self.cc.n_c - self.cc.n_s:
            raise InputError(f"controller {self.name!r}: configuration {self.cc.name} has "
                             f"{self.cc.n_c - self.cc.n_s} actuated coordinates, got n_act = {self.n_act}")
        n = self.cc.n_c
        self.Kp = as_matrix(self.params.Kp, n, "Kp")
        self.Kv = as_matrix(self.params.Kv, n, "Kv")
        self._qc = np.zeros(n)
        self._vc = np.zeros(n)
        self._e = np.zeros(n)
        # the logged signals live in these arrays (a compiled form of the law writes them in place)
        self._sig_x_hat = np.full(6, np.nan)
        self._sig_res = np.zeros(())

    def reset(self):
        self._x_hat = self._xd_hat = None
        self._res = 0.0
        self._e[:] = 0.0
        self._sig_x_hat[:] = np.nan
        self._sig_res[()] = 0.0

    def _sensed(self, key):
        ns, names = self.cc.n_s, list(self.cc.names[self.n_act:])  # q_c = [q_a; q_s]
        try:
            a = np.asarray(self._extra[key], dtype=float)
        except (KeyError, TypeError):
            raise InputError(f"controller {self.name!r} (config {self.cc.name}) needs meas.extra[{key!r}]: the "
                             f"{ns} sensed passive joints {names}") from None
        if a.shape != (ns,) or not np.isfinite(a).all():
            raise InputError(f"controller {self.name!r}: meas.extra[{key!r}] must be {ns} finite values "
                             f"({names}), got {a.tolist()}")
        return a

    def _compute(self, t, qa, va, ref: Reference):
        if ref.x is None or ref.xd is None or ref.xdd is None:
            raise InputError(f"controller {self.name!r} needs a task-space reference (ref.x, ref.xd, ref.xdd)")
        cc, qc, vc, na = self.cc, self._qc, self._vc, self.n_act
        qc[:na], vc[:na] = qa, va
        if cc.n_s:
            qc[na:], vc[na:] = self._sensed("qs"), self._sensed("vs")
        qcd, vcd, acd = self.model.reference(cc, ref.x, ref.xd, ref.xdd)
        # the DKP starts from the last estimate advanced by its velocity (first call: the reference pose)
        x0 = np.asarray(ref.x, float) if self._x_hat is None else self._x_hat + self.dt * self._xd_hat
        m = self.model.evaluate(cc, qc, vc, x0=x0)
        self._x_hat, self._xd_hat, self._res = m.x, m.xd, float(np.sqrt(m.residual @ m.residual))
        self._sig_x_hat[:], self._sig_res[()] = m.x, self._res
        self._e[:] = cc.wrap(qcd - qc)
        a = acd + self.Kv @ (vcd - vc) + self.Kp @ self._e
        np.dot(m.D, a, out=self._tau)
        self._tau += m.c
        self._tau += m.g
        return self._tau

    def _signals(self):
        return {"x_hat": self._sig_x_hat, "dkp_residual": self._sig_res, "e_qc": self._e}
