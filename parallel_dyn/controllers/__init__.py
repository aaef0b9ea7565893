"""Joint-space controllers for the actuated coordinates of a parallel robot (pure numpy/scipy; the
compiled forms of some laws live in parallel_dyn.native.laws).

    from parallel_dyn import controllers as ctl
    c = ctl.create("extended_l1", {"Lambda": 650.0}, n_act=4, dt=1e-4, model=ctl.FunctionModel(fn))
    tau = c.compute(t, ctl.Measurement(qa, va), ctl.Reference(qa_d, va_d, aa_d))
    c.signals()["gamma_ad"]

One law a module, registered by name (`names()`): pd, pd_gravity (pd.py); computed_torque,
computed_torque_task (computed_torque.py); sliding_mode (sliding_mode.py); task_sliding_mode,
task_super_twisting (task_sliding_mode.py); l1, extended_l1 (l1.py);
adaptive_computed_torque (adaptive_computed_torque.py), desired_compensation_adaptive
(desired_compensation.py), slotine_li (slotine_li.py), mrac_adaptive_pd (mrac_adaptive_pd.py), the first
three on adaptive_base.py; extended_ctc (extended_ctc.py, control coordinates of spec 02). The models a
controller is given: models.py.
"""
from . import (adaptive_computed_torque, computed_torque, desired_compensation, l1, mrac_adaptive_pd,  # noqa: F401
               pd, sliding_mode, slotine_li, task_sliding_mode)  # (importing a law registers it)
from .base import Controller, Measurement, Reference, create, get, names, register  # noqa: F401
from .filters import LowPassFilter, proj, proj_box, proj_update  # noqa: F401
from .models import FunctionModel, FunctionRegressorModel, NominalModel, RegressorModel  # noqa: F401
from . import extended_ctc  # noqa: F401,E402  (registers extended_ctc, spec 02 eq 66)
