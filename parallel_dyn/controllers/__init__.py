"""Joint-space controllers for the actuated coordinates of a parallel robot (pure numpy/scipy).

    from parallel_dyn import controllers as ctl
    c = ctl.create("extended_l1", {"Lambda": 650.0}, n_act=4, dt=1e-4, model=ctl.FunctionModel(fn))
    tau = c.compute(t, ctl.Measurement(qa, va), ctl.Reference(qa_d, va_d, aa_d))
    c.signals()["gamma_ad"]

Names (`names()`): pd, pd_gravity, computed_torque, computed_torque_task, sliding_mode (classical.py);
l1, extended_l1 (l1.py); adaptive_computed_torque, desired_compensation_adaptive, slotine_li,
mrac_adaptive_pd (adaptive.py); extended_ctc (extended_ctc.py, Gough-Stewart control coordinates).
"""
from . import classical, l1  # noqa: F401  (registers the controllers)
from .base import (Controller, FunctionModel, Measurement, NominalModel, Reference, create, get,  # noqa: F401
                   names, register)
from .filters import LowPassFilter, proj, proj_box, proj_update  # noqa: F401
from .adaptive import FunctionRegressorModel, RegressorModel  # noqa: F401  (registers the adaptive controllers)
from . import extended_ctc  # noqa: F401,E402  (registers extended_ctc, spec 02 eq 66)
