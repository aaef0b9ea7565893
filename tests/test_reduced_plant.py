"""The reduced-coordinate plants (simulation/plants/translating.py, ups.py; native/translating_plant.cpp, ups_plant.cpp,
the specialised families: Delta-type robots, U-P-S platforms) against the
closed-chain one: the same accelerations as pin.constraintDynamics at consistent states (independently
checked: closure residual, velocity drift, task reading), the same runs to within the
integration scheme, refusals that name what does not fit."""
import re
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from parallel_dyn import closure, controllers as ctl, load, native, simulation as S
from parallel_dyn.dynamics import ForwardDynamicsSettings
from parallel_dyn.errors import InputError, ReducedPlantUnavailable
from parallel_dyn.simulation import plants

DT = 1e-4
SPECIALISED = ("translating", "ups")


def specialised_layout(robot, q):
    """The layout of the specialised family that fits (ReducedPlantUnavailable with each one's reason)."""
    return plants.layout(robot, q, only=SPECIALISED)
EXACT = ForwardDynamicsSettings(0.0, 0.0, 1e-8, 1e-14, 1e-14, 50)  # no Baumgarte term, converged proximal


@pytest.fixture(scope="module", autouse=True)
def built():
    assert native.available(), native.unavailable_reason()


def plant_handle(robot, settings=EXACT, options=None, payload=None):
    """A TranslatingPlant on a closure-solved home state, and its Plant (constraintDynamics on the same Model)."""
    rd = robot.create_data()
    q0 = closure.solve_closure(robot, rd, robot.q_home)
    pl = S.plant.Plant(robot, settings)
    if payload is not None:
        pl.add_payload(payload)
    o = options or S.SimulationOptions()
    L = specialised_layout(robot, q0)
    q, v = q0.copy(), np.zeros(robot.nv)
    h = plants.compiled_plant(native.load(), pl, o, L, q, v, DT, np.zeros(robot.n_act), np.zeros(12))
    S.engines.set_efforts(h, o, None)
    return h, pl, L, q0


def random_states(robot, h, L, q0, n, rng):
    """n consistent tree states (q, v) of random platform motions around home, each checked on its own:
    closure residual and velocity drift J_c v at round-off, and the platform where the reduced state puts it."""
    rd = robot.create_data()
    out = []
    for _ in range(n):
        if L.kind == "translating":
            x0 = np.r_[q0[L.ff_iq:L.ff_iq + 3], q0[L.part_iq]]
            x = x0 + rng.uniform(-1, 1, L.n_x) * np.r_[0.08, 0.08, 0.05, [0.01] * len(L.part_iq)]
            nu = rng.normal(0, 1.0, L.n_x)
            M = pin.SE3(pin.Quaternion(*q0[L.ff_iq + 3:L.ff_iq + 7][[3, 0, 1, 2]]).toRotationMatrix(), x[:3])
        else:  # the platform pose: position and a rotation of up to 0.15 rad about a random axis
            M0 = pin.XYZQUATToSE3(q0[L.ff_iq:L.ff_iq + 7])
            M = pin.SE3(pin.exp3(rng.uniform(-0.15, 0.15, 3)) @ M0.rotation, M0.translation + rng.uniform(-0.05, 0.05, 3))
            x = np.r_[pin.SE3ToXYZQUAT(M), q0[L.free_iq] + rng.uniform(-0.3, 0.3, len(L.free_iq))]  # and an arm's
            nu = rng.normal(0, 0.5, 6 + len(L.free_iq))
        q, v = np.zeros(robot.nq), np.zeros(robot.nv)
        h.tree_state(x, nu, q0, q, v)
        r, J = closure.residual_and_jacobian(robot, rd, q)
        assert np.abs(r).max() < 1e-12 and np.abs(J @ v).max() < 1e-10
        pin.forwardKinematics(robot.model, rd.data, q)
        oM = rd.data.oMi[L.ff_joint]
        np.testing.assert_allclose(oM.translation, M.translation, atol=1e-14)
        np.testing.assert_allclose(oM.rotation, M.rotation, atol=1e-14)
        out.append((q, v))
    return out


@pytest.mark.parametrize("name, n", [("veloce", 1000), ("delta", 300), ("gough_stewart", 1000),
                                     ("wide_open_gs_compare", 300), ("wide_open", 300), ("hexapod_panda", 300)])
def test_accelerations_equal_constraint_dynamics(name, n):
    """Tree accelerations W nu_dot + W_dot nu at random consistent states and random actuator efforts, with
    friction on every joint and a payload on the platform, against pin.constraintDynamics on the same
    Model (no Baumgarte term): equal to 1e-9 relative (the issue's bound; measured about 1e-14)."""
    robot = load(name)
    fr = S.Friction(np.full(robot.nv, 0.03), np.full(robot.nv, 0.02), 0.05)
    payload = S.Payload(0.0, 0.4, np.diag([1e-3, 2e-3, 3e-3]), np.array([0.01, -0.02, 0.005]))
    h, pl, L, q0 = plant_handle(robot, options=S.SimulationOptions(friction=fr), payload=payload)
    rng = np.random.default_rng(3)
    worst = 0.0
    for q, v in random_states(robot, h, L, q0, n, rng):
        tau = rng.uniform(-15, 15, robot.n_act)
        a = np.zeros(robot.nv)
        h.tree_acceleration(q, v, tau, a)
        tf = np.zeros(robot.nv)
        tf[robot.idx_va] = tau
        a_cd = pin.constraintDynamics(pl.model, pl.data, q, v, tf - fr(v), pl.constraint_models,
                                      pl.constraint_datas, pl.prox)
        worst = max(worst, np.abs(a - a_cd).max() / max(1.0, np.abs(a_cd).max()))
    assert worst < 1e-9, worst


def test_payload_edited_into_the_model_is_seen():
    """The plant reads the bodies' inertias from the Model every step: a payload added after the plant
    was built changes its accelerations exactly as it changes constraintDynamics'."""
    robot = load("veloce")
    h, pl, L, q0 = plant_handle(robot)
    q, v = random_states(robot, h, L, q0, 1, np.random.default_rng(0))[0]
    tau = np.array([3.0, -2.0, 1.0, 0.5])
    before, after = np.zeros(robot.nv), np.zeros(robot.nv)
    h.tree_acceleration(q, v, tau, before)
    pl.add_payload(S.Payload(0.0, 1.5))
    h.tree_acceleration(q, v, tau, after)
    tf = np.zeros(robot.nv)
    tf[robot.idx_va] = tau
    a_cd = pin.constraintDynamics(pl.model, pl.data, q, v, tf, pl.constraint_models, pl.constraint_datas, pl.prox)
    assert np.abs(after - before).max() > 1e-2
    np.testing.assert_allclose(after, a_cd, rtol=0, atol=1e-9 * np.abs(a_cd).max())


def test_free_motion_conserves_energy_to_first_order():
    """No actuation, no friction, gravity on: the total energy of a run of 0.2 s changes by O(h) only
    (semi-implicit Euler), and by half as much at h / 2."""
    robot = load("delta")
    drift = []
    for substeps in (1, 2):
        h, pl, L, q0 = plant_handle(robot)
        m, d = pl.model, pl.model.createData()
        energy = lambda q, v: pin.computeKineticEnergy(m, d, q, v) + pin.computePotentialEnergy(m, d, q)  # noqa: E731
        qs, vs = (a.copy() for a in random_states(robot, h, L, q0, 1, np.random.default_rng(5))[0])
        o = S.SimulationOptions(substeps=substeps)
        h2 = plants.compiled_plant(native.load(), pl, o, L, qs, vs, DT / substeps, np.zeros(robot.n_act),
                                    np.zeros(12))  # steps qs, vs in place
        S.engines.set_efforts(h2, o, None)
        e0 = energy(qs, vs)
        worst = 0.0
        for _ in range(2000):
            assert h2.step(np.zeros(robot.n_act), False)
            worst = max(worst, abs(energy(qs, vs) - e0))
        drift.append(worst / max(1.0, abs(e0)))
    assert drift[0] < 1e-3
    assert drift[1] < 0.6 * drift[0]


def run(robot, plant, duration=0.15, **opts):
    rd = robot.create_data()
    q0 = closure.solve_closure(robot, rd, robot.q_home)
    n = int(round(duration / DT))
    k = np.arange(n)[:, None]
    qa = q0[robot.idx_qa] + 0.05 * np.sin(2 * np.pi * 2.0 * k * DT + np.arange(robot.n_act))
    va = np.gradient(qa, DT, axis=0)
    ref = SimpleNamespace(t=np.arange(n) * DT, qa=qa, va=va, aa=np.gradient(va, DT, axis=0))
    c = ctl.create("pd", {"Kp": 400.0, "Kd": 40.0}, robot.n_act, DT)
    o = S.SimulationOptions(dt_control=DT, plant=plant, **opts)
    return S.simulate(robot, c, ref, o, q0=q0, v0=np.zeros(robot.nv))


@pytest.mark.parametrize("name", ["veloce", "delta", "gough_stewart", "isotropic_2r2t", "centaurob"])
def test_run_matches_the_closed_chain_plant_and_keeps_the_closures(name):
    """A PD run with friction and a payload mid-run on both plants: the reduced one holds its closures at
    round-off (the closed chain's drift is Baumgarte-damped, 1e-7 m), and the actuated and task motions
    agree to within the two formulations' first-order integration difference."""
    robot = load(name)
    fr = S.Friction.for_robot(robot, actuated=(0.05, 0.1))
    kw = dict(friction=fr, payload=S.Payload(0.05, 0.3))
    red, cc = run(robot, "reduced", **kw), run(robot, "closed-chain", **kw)
    assert red.metadata["plant"] == "reduced" and cc.metadata["plant"] == "closed-chain"
    assert red.metadata["engine"] == "native-loop"
    res = red["closure_residual"][np.isfinite(red["closure_residual"])]
    assert res.max() < 1e-12
    for k in ("qa", "x"):  # differences of order h: 1e-4 of the motion here, against 1 if either were wrong
        span = np.abs(cc[k] - cc[k][0]).max()
        assert np.abs(red[k] - cc[k]).max() < 2e-3 * span, k


def test_set_state_is_where_the_next_period_starts():
    """CompiledPlantStep.set_state writes the arrays the reduced plant reads: stepping from a state set
    that way equals stepping a plant built at that state."""
    robot = load("veloce")
    h, pl, L, q0 = plant_handle(robot)
    (qa, va), (qb, vb) = random_states(robot, h, L, q0, 2, np.random.default_rng(9))
    tau = np.array([1.0, 2.0, -1.0, 0.0])
    o = S.SimulationOptions()
    step = S.engines.CompiledPlantStep(native.load(), pl, o, qa.copy(), va.copy(), DT, None, L)
    assert step.step(tau, None, 0.0)
    step.set_state(qb, vb)
    assert step.step(tau, None, DT)
    fresh = S.engines.CompiledPlantStep(native.load(), pl, o, qb.copy(), vb.copy(), DT, None, L)
    assert fresh.step(tau, None, 0.0)
    np.testing.assert_allclose(step.q, fresh.q, rtol=0, atol=1e-15)
    np.testing.assert_allclose(step.v, fresh.v, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name, words", [
    ("fourbar", "not a Delta-type chain: it needs one free-flyer joint on the world"),
    ("fourbar", "not a U-P-S platform: it needs one free-flyer joint on the world (the platform), found 0"),
])
def test_robots_that_do_not_fit_are_refused_with_the_reason(name, words):
    """Each specialised family's reason, in one line naming the robot; auto and "reduced" then run the
    generic family (tests/test_generic_plant.py), which every robot fits."""
    robot = load(name)
    q0 = closure.solve_closure(robot, robot.create_data(), robot.q_home)
    with pytest.raises(ReducedPlantUnavailable, match=re.escape(words)) as e:
        specialised_layout(robot, q0)
    assert str(e.value).startswith(f"{name}: no reduced plant applies: not a Delta-type chain")
    for plant in ("auto", "reduced"):
        log = run(robot, plant, duration=0.002)
        assert log.metadata["plant"] == "reduced" and log.metadata["plant_family"] == "generic"


@pytest.mark.parametrize("name", ["gough_stewart", "veloce"])
def test_rotor_inertias_take_the_robot_to_the_generic_family(name):
    """The specialised families' C++ sums the bodies' inertias only: a robot with rotor inertias (armature) is
    refused by them, with the reason, and auto runs the generic family, which reads them
    (tests/test_generic_plant.py). Before, the U-P-S plant ran a platform with 0.5 kg of rotor on each leg as
    if it had none (identified from its runs: |Ia| < 0.002 kg)."""
    robot = load(name).copy()
    robot.model.armature[robot.idx_va] = 0.5
    q0 = closure.solve_closure(robot, robot.create_data(), robot.q_home)
    with pytest.raises(ReducedPlantUnavailable, match="rotor inertias"):
        specialised_layout(robot, q0)
    log = run(robot, "auto", duration=0.002)
    assert log.metadata["plant"] == "reduced" and log.metadata["plant_family"] == "generic"


def test_options_are_checked():
    robot = load("delta")
    with pytest.raises(InputError, match="plant must be 'closed-chain', 'reduced' or 'auto', got 'tree'"):
        run(robot, "tree", duration=0.002)
    with pytest.raises(InputError, match="plant='reduced' is compiled only"):
        run(robot, "reduced", duration=0.002, engine="python")
    log = run(robot, "auto", duration=0.002, engine="python")
    assert log.metadata["plant"] == "closed-chain" and log.metadata["plant_reason"] == "engine='python'"
    push = lambda t: np.zeros(robot.nv)  # noqa: E731  (a Python callable inside the period)
    with pytest.raises(InputError, match="plant='reduced': the reduced plant .* cannot honour the option disturbance"):
        run(robot, "reduced", duration=0.002, disturbance=push)
    log = run(robot, "auto", duration=0.002, disturbance=push)
    assert log.metadata["plant"] == "closed-chain" and "disturbance" in log.metadata["plant_reason"]


def test_a_state_out_of_reach_is_a_divergence_not_a_nan_state():
    """A platform position the arms cannot reach (set from outside: the exact dynamics never gets there,
    its inertia grows without bound at the reach's edge) ends the step with False and a NaN velocity,
    which the loop reports as SimulationDiverged; tree_state raises, naming the reach."""
    robot = load("delta")
    h, pl, L, q0 = plant_handle(robot)
    qs, vs = q0.copy(), np.zeros(robot.nv)
    step = S.engines.CompiledPlantStep(native.load(), pl, S.SimulationOptions(), qs, vs, DT, None, L)
    assert step.step(np.zeros(robot.n_act), None, 0.0)
    far = step.q.copy()
    far[L.ff_iq + 2] -= 5.0  # 5 m below: beyond arm + bar
    step.set_state(far, np.zeros(robot.nv))
    assert not step.step(np.zeros(robot.n_act), None, DT)
    assert np.isnan(step.v).all()
    x = q0[L.ff_iq:L.ff_iq + 3] - [0, 0, 5.0]
    with pytest.raises(RuntimeError, match="outside the arms' reach"):
        h.tree_state(x, np.zeros(L.n_x), q0, np.zeros(robot.nq), np.zeros(robot.nv))


def test_a_serial_arm_on_the_platform_is_in_the_coordinates():
    """The hexapod carrying a Panda: its 9 arm joints are coordinates beside the platform's 6 (15 = the
    closed chain's freedoms), the legs' 18 follow."""
    robot = load("hexapod_panda")
    q0 = closure.solve_closure(robot, robot.create_data(), robot.q_home)
    L = specialised_layout(robot, q0)
    assert L.kind == "ups" and len(L.leg_joint) == 6 and len(L.free_iq) == 9 and L.n_x == 16
    assert [robot.model.names[j] for j in L.free_joints][-2:] == ["panda_finger_joint1", "panda_finger_joint2"]


def test_layout_reads_the_model():
    """The layout of the Veloce: one free flyer, the prismatic plate part, 4 arms, 8 bars of 0.53 m."""
    robot = load("veloce")
    q0 = closure.solve_closure(robot, robot.create_data(), robot.q_home)
    L = specialised_layout(robot, q0)
    assert L.n_x == 4 and len(L.arm_iq) == 4 and len(L.bar_iq) == 8
    assert np.allclose(np.reshape(L.bar_geo, (8, 16))[:, 15], 0.53)
    assert sorted(L.bar_part) == [-1] * 4 + [0] * 4
    np.testing.assert_allclose(L.part_axis, [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("name", ["delta", "gough_stewart"])
def test_the_layout_crosses_as_a_typed_struct_and_a_wrong_one_is_refused(name):
    """The plant takes its family's bound struct (plants.<family>.typed), not a dict; a struct with a
    wrong-sized geometry, or an item of another type, is refused naming the field."""
    mod = native.load()
    r = load(name)
    q0 = closure.solve_closure(r, r.create_data(), r.q_home)
    L = specialised_layout(r, q0)
    typed = {"translating": plants.translating, "ups": plants.ups}[L.kind].typed(mod, L)
    assert type(typed).__name__ == {"translating": "TranslatingLayout", "ups": "UpsLayout"}[L.kind]
    assert typed.ff_joint == L.ff_joint
    pl = S.plant.Plant(r, EXACT)
    args = (pl.model, q0.copy(), np.zeros(r.nv), np.zeros(r.n_act), np.zeros(12), [int(i) for i in r.idx_va], DT, 1,
            int(r.task_frame_id), 1e3)
    cls = {"translating": mod.TranslatingPlant, "ups": mod.UpsPlant}[L.kind]
    with pytest.raises(TypeError):  # (Boost.Python.ArgumentError: no dict overload)
        cls(*args, {k: v for k, v in vars(L).items()})
    if L.kind == "ups":
        with pytest.raises(ValueError, match="UpsLeg.geo: expected 40 numbers, got 39"):
            mod.UpsLeg(1, 0, 0, [0.0] * 39, [0.0] * 3)
        with pytest.raises(ValueError, match="UpsLayout.legs: item 0 has the wrong type"):
            mod.UpsLayout(L.ff_joint, L.ff_iq, L.ff_iv, [1], [], [])
    else:
        with pytest.raises(ValueError, match="TranslatingBar.geo: expected 16 numbers, got 15"):
            mod.TranslatingBar(1, 0, 0, 0, -1, [0.0] * 15)
        with pytest.raises(ValueError, match="TranslatingLayout.arms: item 0 has the wrong type"):
            mod.TranslatingLayout(L.ff_joint, L.ff_iq, L.ff_iv, [], ["arm"], [])
    h = cls(*args, typed)
    assert h.step(np.zeros(r.n_act), False)
