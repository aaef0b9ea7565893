"""The compiled `leg_ctc` law (leg_ctc.cpp, this package's extension module `_centaurob`), registered for
walk.LegCTC on its walk.PlanLegs model, so that `simulation.simulate` runs a walk's control periods in
C++ (law and plant) between its phase events. The definition stays walk.LegCTC's Python `_compute`;
tests/test_centaurob.py compares the two along a walk.
"""
from __future__ import annotations


import numpy as np

from ... import native
from ...native import laws
from .model import LEGS
from .walk import N_RODS, FullConfiguration, LegCTC, PlanLegs

EXTENSION = native.register_extension(f"{__package__}._centaurob")  # CMakeLists.txt beside this file


def make_law(mod, controller: LegCTC, run: laws.Run | None):
    """The C++ form of a `leg_ctc` controller for a run: reads its params (omega, zeta), its model (the
    PlanLegs: robot, plan, foot poses at the plan samples) and writes its `output`."""
    if run is None or not isinstance(run.options.extra_sensors, FullConfiguration):
        raise laws.Unsupported("it reads the plant's full configuration: extra_sensors must be "
                               "walk.FullConfiguration()")
    pl, c = controller.model, controller.model.c
    m = c.robot.model
    f = lambda a: np.ascontiguousarray(a, float)  # noqa: E731
    legs = []
    for leg in LEGS:
        rel = pl.rel[leg]
        legs.append({"hip_points": f(c.hip_points[leg]), "foot_points": f(c.foot_points[leg]),
                     "rel_pos": f([M.translation for M in rel]), "rel_rot": f([M.rotation.ravel() for M in rel]),
                     "struts": [int(i) for i in c.strut_index[leg]], "iq_foot": int(c.iq[leg]["foot"]),
                     "group": [m.getJointId(f"foot{leg}_free")] + [m.getJointId(f"{leg}{i}_l")
                                                                  for i in range(1, N_RODS + 1)]})
    stance = [sum(1 << LEGS.index(leg) for leg in sg[2]) for sg in pl.plan.segments]
    plan = {"dt": float(pl.plan.params.dt), "n_samples": len(pl.plan.t), "starts": f(pl.starts),
            "stance": stance, "tol": float(pl.tol)}
    p = controller.params
    return mod.LegCTCLaw(m, legs, plan, int(c.iq_hip), int(controller.n_act), float(p.omega ** 2),
                         float(2 * p.zeta * p.omega), controller.output)


LAW = laws.register(LegCTC, make_law, model=PlanLegs, extension=EXTENSION, honours=("extra_sensors",))
