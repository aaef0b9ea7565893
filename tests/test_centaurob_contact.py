"""CENTAUROB on contact (issue 27 item 4): the stance welds' reaction wrenches, the contact check
(unilateral CoP, friction cone), a walk that pulls on the ground refused, and the walk replayed in
MuJoCo on real contacts."""
import copy
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from parallel_dyn.cases.centaurob import contact as C, gait, statics, terrain as T, walk
from parallel_dyn.cases.centaurob.model import Centaurob, foot_pose


@pytest.fixture(scope="module")
def cb():
    return Centaurob()


class FakeLog(dict):
    """The parts of a SimulationLog that the contact functions read."""

    def __init__(self, t, options=None, **signals):
        super().__init__(**signals)
        self.t = np.asarray(t, float)
        self.metadata = {"options": options or {"baumgarte": walk.BAUMGARTE, "proximal": (1e-12, 1e-6, 1e-8, 20)}}


def _fast(cb):
    fast = copy.copy(cb)
    fast.p = dict(cb.p, strut_speed_max=1.0)
    return fast


def test_weld_wrenches_carry_the_robot_and_are_the_planned_loads(cb):
    """At rest under the feed-forward, the welds' forces (constraintDynamics) hold the robot: one foot
    carries the weight at the CoG's projection; in double support the two carry the loads that
    walk.double_support_loads designed (a least-squares statics, computed independently), each CoP on
    its own sole."""
    ter = T.get("flat", cb.p)
    pl = gait.plan(ter, gait.GaitParams.from_params(cb.p, ter, cycles=1, dt=0.4), robot=cb, forces=False)
    F = walk.feedforward(pl, cb)
    k_double = 2  # the shift from foot A to foot B
    t0, t1, stance, poses = pl.segments[k_double]
    idx = np.flatnonzero((pl.t >= t0 - 1e-9) & (pl.t < t1 - 1e-9))
    single = [i for i, st in enumerate(pl.stance) if st == ("A",)][2]
    rows = np.r_[single, idx[1:-1:3]]
    log = FakeLog(pl.t[rows], q=pl.q[rows], v=np.zeros((len(rows), cb.robot.nv)), tau=F[rows])
    W = C.reaction_wrenches(pl, cb, log, 0.4)
    weight = cb.mass * cb.robot.gravity
    foot = cb.foot_pose(pl.q[single], "A")
    np.testing.assert_allclose(W["A"][0, :3], [0, 0, weight], atol=1e-6)
    assert np.isnan(W["B"][0]).all()  # the swing foot carries nothing
    cop = np.array([-W["A"][0, 4], W["A"][0, 3]]) / W["A"][0, 2]
    np.testing.assert_allclose(cop, foot.actInv(pl.cog[single])[:2], atol=1e-9)
    planned = walk.double_support_loads(pl, cb, k_double, idx[1:-1:3])
    total = np.zeros(len(planned))
    for leg in ("A", "B"):
        want = np.array([-lam[f"foot{leg}_ground"] for lam in planned])
        np.testing.assert_allclose(W[leg][1:], want, atol=1e-6 * weight)
        total += W[leg][1:, 2]
        sole = C.sole_contacts(cb, ter, leg, poses[leg])
        cops = np.column_stack([-want[:, 4], want[:, 3]]) / want[:, 2:3]
        assert C.polygon_margins(sole.polygon, cops).min() > 0.04
    np.testing.assert_allclose(total, weight, rtol=1e-9)


def test_walk_and_replay_refuse_bad_options(cb):
    from parallel_dyn.cases.centaurob import mujoco_replay as MR
    from parallel_dyn.errors import InputError
    with pytest.raises(InputError, match="walk.simulate: contact 'warn'; use 'refuse', 'report' or None"):
        walk.simulate(None, contact="warn")
    with pytest.raises(InputError, match=r"replay: the control period 0.0021 s is not a multiple"):
        MR.replay(_single_foot_plan(cb)[0], cb, FakeLog([0.0]), 0.0021)


def _single_foot_plan(cb):
    pose = foot_pose(0, 0, 0, 0)
    return SimpleNamespace(segments=[(0.0, 10.0, ("A",), {"A": pose})], terrain=T.get("flat", cb.p)), pose


@pytest.mark.parametrize("wrench,test,margin", [
    ((0, 0, -50, 0, 0, 0), "normal force", -50.0),  # the foot pulls on the ground
    ((0, 0, 300, 0, -300 * 0.1, 0), "centre of pressure", -(0.1 - 0.14 * np.cos(np.radians(70)))),  # CoP 0.1 m ahead
    ((0.6 * 300, 0, 300, 0, 0, 0), "friction", None),  # slides: 0.6 fz tangential
    ((0, 0, 300, 0, 0, 0.5 * 300 * 0.15), "friction", None),  # twists: more torsion than mu fz r_max
])
def test_contact_check_refuses_pulling_tipping_sliding_and_twisting(cb, wrench, test, margin):
    pl, _ = _single_foot_plan(cb)
    t = np.arange(5) * 0.25
    W = np.tile([0, 0, 300.0, 0, 0, 0], (5, 1))
    W[2] = wrench
    wr = {"A": W, "B": np.full((5, 6), np.nan)}
    log = FakeLog(t)
    with pytest.raises(C.ContactRefused, match=rf"foot A at t = 0\.500 s fails the {test} test") as e:
        C.check(pl, cb, log, 0.25, wrenches=wr)
    assert (e.value.t, e.value.foot, e.value.test) == (0.5, "A", test)
    if margin is not None:
        assert e.value.margin == pytest.approx(margin, abs=1e-9)
    rep = C.check(pl, cb, log, 0.25, wrenches=wr, refuse=False)  # report only
    assert [v[:3] for v in rep.violations] == [(0.5, "A", test)] and not rep.ok
    # the weight at the sole's centre: the polygon's margin there, all of mu fz to spare
    M = rep.margins["A"]
    assert M.cop_margin[0] == pytest.approx(0.14 * np.cos(np.radians(70)), abs=1e-12)
    assert M.friction_margin[0] == pytest.approx(0.5 * 300, rel=1e-12) and M.required_mu[0] == 0


def test_closed_form_friction_test_is_sufficient_against_the_lp(cb):
    """Wherever the closed-form test passes, point forces in the (linearised) cones exist (the LP);
    the LP accepts some the closed form does not (it is only sufficient)."""
    _, pose = _single_foot_plan(cb)
    sole = C.sole_contacts(cb, T.get("flat", cb.p), "A", pose)
    rng = np.random.default_rng(4)
    fz = 300.0
    cop = rng.uniform(-0.05, 0.05, (60, 2))
    ft = rng.uniform(-0.3, 0.3, (60, 2)) * fz
    mz = rng.uniform(-12, 12, 60)
    W = np.column_stack([ft, np.full(60, fz), cop[:, 1] * fz, -cop[:, 0] * fz, mz + cop[:, 0] * ft[:, 1] - cop[:, 1] * ft[:, 0]])
    fm, _ = C.foot_margins(sole, W, 0.5)
    lp = np.array([C._lp_feasible(sole, w, 0.5) for w in W])
    closed = fm.friction_margin >= 0
    assert closed.sum() > 10 and lp[closed].all()
    assert (lp & ~closed).any()


def test_a_foot_lifted_while_still_welded_is_refused(cb, monkeypatch):
    """The plan's first swing with foot B kept welded (that phase's stance says both feet; the strut
    lengths and forces the plan's own): the law lifts it, the weld holds it down; the walk is refused
    during the lift, naming foot B and the pull."""
    fast = _fast(cb)
    ter = T.get("flat", fast.p)
    g = gait.GaitParams.from_params(fast.p, ter, cycles=1, dt=0.05, swing_speed=0.1, hip_speed=0.1)
    pl = gait.plan(ter, g, robot=fast, forces=False)
    t_lift, t1, _, poses = pl.segments[1]
    bad = copy.copy(pl)
    bad.segments = list(pl.segments)
    bad.segments[1] = (t_lift, t1, ("A", "B"), {"A": poses["A"], "B": pl.segments[0][3]["B"]})
    ff = walk.feedforward(pl, fast)
    monkeypatch.setattr(walk, "feedforward", lambda plan, c: ff)
    with pytest.raises(C.ContactRefused, match="foot B at t = ") as e:
        walk.simulate(bad, fast, dt=2e-3, duration=t_lift + 1.0)
    assert e.value.foot == "B" and t_lift < e.value.t < t_lift + 1.0
    assert e.value.test == "normal force" and e.value.margin < -C.PULL_TOL * fast.mass * 9.81
    assert e.value.result.contact is None and e.value.result.wrench["B"].shape[1] == 6
    assert np.nanmin(e.value.result.wrench["B"][:, 2]) < -50  # it pulls hard


def test_book_walk_passes_contact_and_replays_in_mujoco_short(cb):
    """The flat walk to 2 s after B's lift-off (the shift onto foot A, the lift-off, the first of its
    swing) passes the contact check; replayed in MuJoCo on contacts the hip stays within 5 mm of ours and
    no stance foot slides 1 mm."""
    from parallel_dyn.cases.centaurob import mujoco_replay as MR
    pytest.importorskip("mujoco")
    ter = T.get("flat", cb.p)
    pl = gait.plan(ter, gait.GaitParams.from_params(cb.p, ter, cycles=1), robot=cb, forces=False)
    res = walk.simulate(pl, cb, dt=cb.p["control_period"], duration=pl.segments[1][0] + 2.0)
    rep = res.contact
    assert rep.ok and rep.mu == 0.5
    m = rep.minima()
    assert m["fz_N"] > -rep.pull_tol and m["cop_margin_m"] > 0.03 and m["required_mu"] < 0.1
    assert np.isnan(res.wrench["B"][-1]).all() and res.wrench["A"][-1, 2] > 380  # B swings, A carries it
    rr = MR.replay(pl, cb, res.log, cb.p["control_period"])
    assert rr.diverged is None
    assert rr.max_hip_deviation_m < MR.MAX_HIP_DEVIATION and rr.max_slide_m < MR.MAX_SLIDE
    assert rr.feet_mujoco["B"][-1, 2] > 0.04  # the swing foot really left the ground
    assert np.abs(rr.feet_mujoco["A"][:, 2]).max() < 1e-4  # and the stance sole sits on it


@pytest.mark.slow
def test_book_walk_on_flat_replays_in_mujoco_whole():
    """The whole flat walk (one gait cycle): contact check and MuJoCo replay (166 s on 2 cores at load 8)."""
    from parallel_dyn.cases.centaurob import mujoco_replay as MR
    pytest.importorskip("mujoco")
    c = Centaurob()
    ter = T.get("flat", c.p)
    pl = gait.plan(ter, gait.GaitParams.from_params(c.p, ter, cycles=1), robot=c, forces=False)
    res = walk.simulate(pl, c, dt=c.p["control_period"])
    assert res.completed and res.contact.ok
    rr = MR.replay(pl, c, res.log, c.p["control_period"])
    assert rr.max_hip_deviation_m < MR.MAX_HIP_DEVIATION and rr.max_slide_m < MR.MAX_SLIDE


@pytest.mark.parametrize("name", ["rough", "straight_stairs"])
def test_replay_scene_terrain_is_the_height_function_under_the_soles(cb, name):
    """MuJoCo's heightfield under every planned foothold's sole spheres is the terrain's height."""
    import mujoco
    from parallel_dyn.cases.centaurob import mujoco_replay as MR
    ter = T.get(name, cb.p)
    pl = gait.plan(ter, gait.GaitParams.from_params(cb.p, ter, cycles=1, dt=0.4), robot=cb, forces=False)
    m, d = MR.scene(cb, pl).compile()
    mujoco.mj_forward(m, d)
    geomid = np.array([-1], dtype=np.int32)
    err = []
    for _, _, stance, poses in pl.segments:
        for leg in stance:
            pts = statics.to_world(poses[leg], MR.sole_spheres(cb, leg))
            for x, y, z in pts:
                dist = mujoco.mj_ray(m, d, np.array([x, y, z + 1.0]), np.array([0, 0, -1.0]),
                                    np.array([0, 0, 0, 1, 0, 0], np.uint8), 1, -1, geomid)
                assert m.geom(geomid[0]).name == "terrain"
                err.append(z + 1.0 - dist - float(ter.height(x, y)))
    assert np.abs(err).max() < 5e-4


def test_a_rigid_foot_b_on_three_contacts_cannot_hold_the_planned_margin(cb):
    """Why the rough walk fails in MuJoCo (docs/guide/centaurob.md): a rigid sole on a smooth heightfield
    rests on three of its contact spheres, and no triangle of foot B's spheres contains a disc of the
    planner's target radius (min_margin + 1 cm); the flat sole's whole polygon does."""
    import itertools
    from parallel_dyn.cases.centaurob import mujoco_replay as MR
    P = MR.sole_spheres(cb, "B")
    t = np.array(list(itertools.combinations(range(len(P)), 3)))
    a, b, c = P[t[:, 0]], P[t[:, 1]], P[t[:, 2]]
    area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    half_perimeter = 0.5 * (np.linalg.norm(b - a, axis=1) + np.linalg.norm(c - b, axis=1) + np.linalg.norm(a - c, axis=1))
    inradius = (area / half_perimeter).max()
    assert 0.04 < inradius < cb.p["min_margin"] + 0.01
    whole = statics.chebyshev_centre(statics.support_polygon(P))[1]
    assert whole > cb.p["min_margin"] + 0.01
