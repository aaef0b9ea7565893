"""Every registered controller tracks the first pick-and-place move of Veloce (0.2 s at 10 kHz).

Plant: the full model; controller models: the book's simplified model (veloce_simplified). Bounds are
about 3x the RMS joint errors measured when they were set (shown in the comments), so a controller
that regresses or goes unstable fails.
"""
import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import controllers as ctl, simulation as S, trajectories as T
from parallel_dyn.nominal import ClosedChainModel, feedforward
from parallel_dyn.regressor import ClosedChainRegressorModel

DT = 1e-4
# controller: (parameters, RMS bound [deg]); measured RMS in the comment
CASES = {
    "pd": (None, 0.075),  # 0.0246
    "pd_gravity": (None, 0.05),  # 0.0161
    "computed_torque": (None, 0.022),  # 0.00718
    "computed_torque_task": (None, 0.022),  # 0.00723
    "sliding_mode": (None, 0.0075),  # 0.00239
    "l1": (None, 0.06),  # 0.0205
    "extended_l1": (None, 0.001),  # 0.000318
    "adaptive_computed_torque": ({"Gamma": 0.01, "accel": "estimated"}, 0.012),  # 0.00398 (0.00718 with Gamma = 0)
    "desired_compensation_adaptive": (None, 0.015),  # 0.00487
    "slotine_li": (None, 0.012),  # 0.00384
    "mrac_adaptive_pd": (None, 1.3),  # 0.441: model-free, adapts its PD gains from low defaults
    "task_sliding_mode": ({"K": [20.0, 20.0, 20.0, 0.05], "phi": [0.02, 0.02, 0.02, 0.5]}, 0.01),  # 0.00332
    "task_super_twisting": (None, 0.008),  # 0.00261
}
REGRESSOR = {"adaptive_computed_torque", "desired_compensation_adaptive", "slotine_li"}


@pytest.fixture(scope="module")
def setup():
    r = pd.load("veloce")
    ref = T.sample_actuated(r, r.create_data(), pd.trajectory("veloce", "pick-and-place"), 0.1 + np.arange(2000) * DT)
    return r, ref, pd.load("veloce_simplified")


GOUGH_STEWART_ONLY = {"extended_ctc"}  # needs the sensed U joints of spec 02 (tests/test_extended_ctc.py)


def test_every_controller_has_a_veloce_case():
    """Every law of the core's controllers/; a case package's own laws (CENTAUROB's leg_ctc, registered
    once it is imported) are tested with their robot."""
    import parallel_dyn.cases.centaurob  # noqa: F401  (its laws registered: they must not count here)
    core = {n for n in ctl.names() if ctl.get(n).__module__.startswith("parallel_dyn.controllers.")}
    assert "leg_ctc" in ctl.names() and "leg_ctc" not in core
    assert set(CASES) == core - GOUGH_STEWART_ONLY


# In the default run: the book's law on Veloce and one of each kind (joint PD, model-based, task-space);
# the others' closed-loop behaviour is checked on lighter robots (tests/test_controller_behaviour.py),
# their Veloce run (8-20 s each on the 2-core CI) with --slow
DEFAULT = {"extended_l1", "computed_torque", "pd_gravity", "task_sliding_mode"}


@pytest.mark.parametrize("name", [n if n in DEFAULT else pytest.param(n, marks=pytest.mark.slow) for n in sorted(CASES)])
def test_controller_tracks_veloce_move(setup, name):
    plant, ref, nominal = setup
    params, bound = CASES[name]
    cls = ctl.get(name)
    model = (ClosedChainRegressorModel(nominal, basis="auto") if name in REGRESSOR
             else ClosedChainModel(nominal) if cls.needs_model else None)
    ref.tau_ff = feedforward(ClosedChainModel(nominal), ref) if name == "extended_l1" else None
    log = S.simulate(plant, ctl.create(name, params, 4, DT, model), ref, S.SimulationOptions(dt_control=DT))
    e = np.degrees(log["qa_ref"] - log["qa"])
    assert np.sqrt(np.mean(e ** 2)) < bound
    assert np.abs(log["tau"]).max() < 127  # within the ETEL motors' peak torque
