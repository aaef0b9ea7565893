"""Extended CTC (spec 02 eq 66), its gains (§10) and the single-run simulation protocol (§10)."""
import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn import controllers as ctl, dynamics as D
from parallel_dyn.cases.gough_stewart import control_coordinates as CC
from parallel_dyn.controllers.extended_ctc import ctc_gains
from parallel_dyn.errors import InputError, UnknownNameError
from parallel_dyn.nominal import ClosedChainModel
from parallel_dyn.cases.gough_stewart import ectc_protocol as study

DT = 5e-3


@pytest.fixture(scope="module")
def robot():
    return pd.load("gough_stewart")


@pytest.fixture(scope="module")
def ref():
    return study.helix_reference(-1.5, 0.5)


def _reference(ref, k):
    return ctl.Reference(ref.qa[k], ref.va[k], ref.aa[k], ref.x[k], ref.xd[k], ref.xdd[k])


def _measurement(cc, x, xd, rng=None, noise=0.0):
    """Consistent measurements of configuration cc at platform motion (x, xd), optionally off by noise."""
    lm = CC.leg_maps(x)
    q, qd = lm.q.copy(), lm.J_q @ xd
    if rng is not None:
        q += rng.normal(0, noise, 18)
        qd += rng.normal(0, 10 * noise, 18)
    s = cc.sensed_book_idx
    return ctl.Measurement(q[:6], qd[:6], {"qs": q[s], "vs": qd[s]})


# --- gains ---------------------------------------------------------------------------------------------
def test_gains_from_overshoot_and_peak_time():
    g = ctc_gains(0.05, 0.05)
    assert g.zeta == pytest.approx(0.6901, abs=1e-4)
    assert g.wn == pytest.approx(86.82, abs=1e-2)
    assert g.Kp == pytest.approx(7537.6, abs=0.1)
    assert g.Kv == pytest.approx(119.83, abs=0.01)
    # the step response of e'' + Kv e' + Kp e = 0 has that overshoot at that time
    t = np.linspace(0, 0.2, 200001)
    wd = g.wn * np.sqrt(1 - g.zeta ** 2)
    y = 1 - np.exp(-g.zeta * g.wn * t) * (np.cos(wd * t) + g.zeta / np.sqrt(1 - g.zeta ** 2) * np.sin(wd * t))
    assert y.max() - 1 == pytest.approx(0.05, abs=1e-6)
    assert t[np.argmax(y)] == pytest.approx(0.05, abs=1e-5)
    p = ctl.get("extended_ctc").Params()
    assert (p.Kp, p.Kv) == (g.Kp, g.Kv)  # the defaults
    for bad in ((0.0, 0.05), (1.2, 0.05), (0.05, 0.0), (0.05, -1.0)):
        with pytest.raises(InputError):
            ctc_gains(*bad)


# --- the controller -------------------------------------------------------------------------------------
def test_registered_and_validated():
    assert "extended_ctc" in ctl.names()
    model = CC.ControlCoordinateModel()
    with pytest.raises(UnknownNameError, match="sensor configuration"):
        ctl.create("extended_ctc", {"config": "7"}, n_act=6, dt=DT, model=model)
    with pytest.raises(InputError, match="needs a nominal model"):
        ctl.create("extended_ctc", {"config": "2"}, n_act=6, dt=DT)
    with pytest.raises(InputError, match="ControlCoordinateModel"):
        ctl.create("extended_ctc", {}, n_act=6, dt=DT, model=ctl.FunctionModel(lambda qa, va: None))
    with pytest.raises(InputError, match="Kp"):
        ctl.create("extended_ctc", {"config": "3", "Kp": np.ones(6)}, n_act=6, dt=DT, model=model)  # needs n_c = 12


def test_missing_inputs_give_clear_errors(ref):
    c = ctl.create("extended_ctc", {"config": "4"}, n_act=6, dt=DT, model=CC.ControlCoordinateModel())
    r = _reference(ref, 0)
    with pytest.raises(InputError, match=r"meas.extra\['qs'\]"):
        c.compute(0.0, ctl.Measurement(ref.qa[0], ref.va[0]), r)
    with pytest.raises(InputError, match="task-space reference"):
        c.compute(0.0, _measurement(c.cc, ref.x[0], ref.xd[0]), ctl.Reference(ref.qa[0], ref.va[0], ref.aa[0]))
    with pytest.raises(InputError, match="12 finite values"):
        c.compute(0.0, ctl.Measurement(ref.qa[0], ref.va[0], {"qs": np.zeros(3), "vs": np.zeros(3)}), r)


def test_configuration1_is_classical_computed_torque(robot, ref):
    """Same gains, same nominal robot, same (off-reference) states: equal actuator forces."""
    g = ctc_gains()
    ext = ctl.create("extended_ctc", {"config": "1"}, n_act=6, dt=DT, model=CC.ControlCoordinateModel(robot))
    ctc = ctl.create("computed_torque", {"Kp": g.Kp, "Kd": g.Kv}, n_act=6, dt=DT, model=ClosedChainModel(robot))
    rng = np.random.default_rng(0)
    for k in range(0, 100, 7):
        meas = _measurement(ext.cc, ref.x[k] + rng.normal(0, 2e-3, 6), ref.xd[k] + rng.normal(0, 0.05, 6))
        r = _reference(ref, k)
        t1, t2 = ext.compute(k * DT, meas, r), ctc.compute(k * DT, meas, r)
        np.testing.assert_allclose(t1, t2, rtol=1e-8, atol=1e-8)
        assert np.abs(t1 - D.inverse_dynamics_task(robot, robot.create_data(), ref.x[k], ref.xd[k],
                                                   ref.xdd[k]).tau_a).max() > 1e-3  # the states are off


@pytest.mark.parametrize("name", ["1", "2", "3", "4"])
def test_on_the_reference_every_configuration_commands_the_inverse_dynamics(robot, ref, name):
    c = ctl.create("extended_ctc", {"config": name}, n_act=6, dt=DT, model=CC.ControlCoordinateModel(robot))
    for k in (0, 40, 99):
        tau = c.compute(k * DT, _measurement(c.cc, ref.x[k], ref.xd[k]), _reference(ref, k))
        core = D.inverse_dynamics_task(robot, robot.create_data(), ref.x[k], ref.xd[k], ref.xdd[k]).tau_a
        np.testing.assert_allclose(tau, core, atol=1e-8)
        np.testing.assert_allclose(c.signals()["x_hat"], ref.x[k], atol=1e-10)


def test_redundant_configurations_spread_the_correction(robot, ref):
    """A pose error seen by the passive sensors only changes the forces of configuration 4, not 1."""
    k = 20
    r = _reference(ref, k)
    taus = {}
    for name in ("1", "4"):
        c = ctl.create("extended_ctc", {"config": name}, n_act=6, dt=DT, model=CC.ControlCoordinateModel(robot))
        m0 = _measurement(c.cc, ref.x[k], ref.xd[k])
        m1 = ctl.Measurement(m0.qa, m0.va, {"qs": m0.extra["qs"] + 1e-3, "vs": m0.extra["vs"]})
        taus[name] = c.compute(0.0, m0, r), c.compute(0.0, m1, r)
    np.testing.assert_allclose(*taus["1"], atol=1e-12)
    assert np.abs(taus["4"][0] - taus["4"][1]).max() > 1e-2


# --- the simulation protocol ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["1", "4"])
def test_short_run_tracks_at_level_0(name):
    r = study.run_one(name, 0.0, run=0, seed=0, duration=0.5)
    assert r["status"] == "ok", r.get("reason")
    # payload (1 kg on a 1.5 kg platform) and friction are unmodelled: mm-level errors (measured ~3 mm peak)
    assert 0 < r["iae_pos"] < 4e-3 and 0 < r["iae_ori"] < 4e-3
    assert r["iae_pos_norm"] <= r["iae_pos"] and r["iae_ori_norm"] <= r["iae_ori"]
    assert r["max_pos_err"] < 6e-3


def test_runs_are_deterministic_and_share_the_plant_across_configurations():
    a = study.run_one("2", 1.0, run=3, seed=5, duration=0.1)
    b = study.run_one("2", 1.0, run=3, seed=5, duration=0.1)
    assert a["iae_pos"] == b["iae_pos"] and a["iae_ori"] == b["iae_ori"]
    assert study.plant_seed(5, 1.0, 3) == a["plant_seed"] == study.run_one("3", 1.0, 3, 5, duration=0.1)["plant_seed"]
    assert len({study.plant_seed(0, lv, r) for lv in (0, 0.25, 0.5) for r in range(3)}) == 9


def test_halving_the_integration_step_changes_the_iae_little():
    """The substep choice: h = 0.125 ms vs 0.0625 ms changes the IAE by under 3 % on a short run
    (protocol p2 on its former reduced plant, config 4, 100 %, 0.3 s: 2.47 % position, 0.16 % orientation; 3.5 s
    runs: 1.6-2.3 % position, 0.3-0.4 % orientation; the closed-chain plant: 2.0-2.7 % and 0.2-0.35 %;
    first-order convergence, the same h for every configuration)."""
    a = study.run_one("4", 1.0, 0, 0, duration=0.3, substeps=study.SUBSTEPS)
    b = study.run_one("4", 1.0, 0, 0, duration=0.3, substeps=2 * study.SUBSTEPS)
    for k in ("iae_pos", "iae_ori"):
        assert abs(a[k] - b[k]) < 0.03 * b[k], (k, a[k], b[k])


def test_bad_arguments_raise_and_divergence_is_reported():
    with pytest.raises(UnknownNameError, match="sensor configuration"):
        study.run_one("5", 0.0, 0, 0)
    for lv in (1.5, -0.1):
        with pytest.raises(InputError, match="level"):
            study.run_one("1", lv, 0, 0)
    with pytest.raises(InputError, match="run"):
        study.run_one("1", 0.5, -1, 0)
    r = study.run_one("4", 0.0, 0, 0, duration=0.2, controller_params={"Kp": 1e6, "Kv": 2e3})  # unstable at 5 ms
    assert r["status"] == "failed" and "SimulationDiverged" in r["reason"]


def _committed_row(folder, file, key):
    import csv

    from parallel_dyn import native, registry
    path = registry.results_dir() / folder / file
    if not path.exists():
        pytest.skip(f"{path} is not in this checkout")
    if key.startswith(("p2", "p3")) and not native.available():
        pytest.skip(f"{key[:2]} runs compiled only: {native.unavailable_reason()}")
    row = next(r for r in csv.DictReader(path.open()) if r["key"] == key)
    return row, (row["config"], float(row["level"]) / 100, int(row["run"]), int(row["seed"]), float(row["duration"]))


IAES = ("iae_pos", "iae_pos_norm", "iae_ori", "iae_ori_norm")


@pytest.mark.parametrize("folder, file, key, plant_model", [
    ("extended-ctc", "runs.csv", "p1-c1-l0-r0-s0-d3.5", None), ("extended-ctc", "runs.csv", "p1-c3-l50-r7-s0-d3.5", None),
    ("extended-ctc-p2", "closed_chain_plant_runs.csv", "p2-c2-l25-r0-s0-d3.5", "closed-chain"),
    ("extended-ctc-p2", "closed_chain_plant_runs.csv", "p2-c1-l0-r15-s0-d3.5", "closed-chain"),
    ("extended-ctc-p3", "runs.csv", "p3-c2-l75-r120-s0-d3.5", None), ("extended-ctc-p3", "runs.csv", "p3-c4-l100-r349-s0-d3.5", None)])
def test_committed_study_runs_are_reproduced(folder, file, key, plant_model):
    """Rows of the committed studies run again by today's code: p1's (results/extended-ctc/runs.csv, the
    Python law), p2's on the closed-chain plant (results/extended-ctc-p2/closed_chain_plant_runs.csv) and
    p3's on the exact reduced plant (results/extended-ctc-p3/runs.csv), the last two the compiled law through
    simulation.simulate. On the machine that computed them the IAEs are equal to
    the last bit. Another CPU makes OpenBLAS choose other kernels, whose rounding differs in the last
    digits: on an AMD EPYC (AVX2) 3.5e-14 and 2.9e-13 relative for the p1 rows, and forcing
    OPENBLAS_CORETYPE=Haswell, Sandybridge or Prescott gives yet other last digits. 1e-12 relative allows
    that rounding and nothing more."""
    row, args = _committed_row(folder, file, key)
    out = study.run_one(*args, protocol=key.split("-")[0], plant_model=plant_model)
    assert out["status"] == "ok"
    for k in IAES:
        assert out[k] == pytest.approx(float(row[k]), rel=1e-12, abs=0), k


@pytest.mark.parametrize("key", ["p2-c2-l75-r120-s0-d3.5", "p2-c4-l100-r349-s0-d3.5"])
def test_committed_p2_runs_move_less_than_the_integration_scheme_spread(key):
    """results/extended-ctc-p2/runs.csv was computed on p2's former reduced plant (the book's coordinates:
    semi-implicit Euler on the roll-pitch-yaw pose), p3's is the registered U-P-S plant (on the
    quaternion pose and the world twist): both exact, so the runs may differ by the integration schemes
    only. The change must be well inside that scheme's own first-order spread, what halving h changes
    (measured on 5 committed rows: the position IAEs moved +0.2 to +1.0 %, a fifth to a third of
    halving h's -2.5 to -4.3 %; the orientation IAEs 0.03 % at most, a tenth of 0.3-0.5 %)."""
    row, args = _committed_row("extended-ctc-p2", "runs.csv", key)
    a = study.run_one(*args, return_log=True)
    b = study.run_one(*args, substeps=2 * study.SUBSTEPS)
    assert a["status"] == b["status"] == "ok" and a["log"].metadata["plant_family"] == "ups"
    for k in IAES:
        assert abs(a[k] / float(row[k]) - 1) < 0.5 * abs(b[k] / a[k] - 1), k
