"""parallel_dyn.closure against its mutmut mutants (pyproject.toml [tool.mutmut]).

Independent references: the residual written from the URDF's numbers (anchor 2 minus anchor 1 in
anchor 1's frame, by forward kinematics; a masked point's axes; a joint coupling's polynomial), its
Jacobian and drift by finite differences along Pinocchio's integrate (J = dr/dv, drift = d(J v)/dt),
and what the solvers promise: the fixed joints kept, every loop closed to round-off, the warm start,
the words of a failure. Robots: the four-bar, variants of it (a masked point with two joint couplings,
a revolute closure, one that cannot close), a serial arm, the 2R2T robot (welds) and the Delta.
Equivalent mutants: tools/equivalent_mutants.md."""
import re

import numpy as np
import pinocchio as pin
import pytest

import parallel_dyn as pd
from parallel_dyn import closure
from parallel_dyn.errors import ClosureError
from parallel_dyn.robot import robot_from_text

from conftest import arm_urdf, fd_closure_jacobian

LOOP = ('<loop_closure name="loop" type="spherical">\n    <link1 link="coupler" rpy="0 0 0" xyz="1.0 0 0"/>\n'
        '    <link2 link="rocker" rpy="0 0 0" xyz="0.8 0 0"/>\n  </loop_closure>')
UP = 'rpy="-1.5707963267948966 0 0"'
GEARS = ('<joint_coupling name="gear" joint="rocker_joint" with="crank_joint" polycoef="0.1 -0.5 0.3" origin="0.2 0.05"/>'
         '<joint_coupling name="hold" joint="coupler_joint" polycoef="0.4 1 2" origin="0.1 0"/>')  # no `with`: 0.5
VARIANTS = {
    "masked": '<loop_closure name="loop" type="masked_point" axes="xz"><link1 link="coupler" xyz="1.0 0 0"/>'
              '<link2 link="rocker" xyz="0.8 0 0"/></loop_closure>' + GEARS,
    "revolute": f'<loop_closure name="loop" type="revolute"><link1 link="coupler" xyz="1.0 0 0" {UP}/>'
                f'<link2 link="rocker" xyz="0.8 0 0" {UP}/></loop_closure>',
    # the coupler's anchor 0.2 from its joint, the rocker's 0.1 from its pivot 1.0 away: 0.3 + 0.2 + 0.1 < 1
    "short": '<loop_closure name="loop" type="spherical"><link1 link="coupler" xyz="0.2 0 0"/>'
             '<link2 link="rocker" xyz="0.1 0 0"/></loop_closure>',
}


@pytest.fixture(scope="module")
def robots():
    base = pd.load("fourbar")
    assert LOOP in base.urdf_text
    out = {"fourbar": base, "arm": robot_from_text(arm_urdf(), "arm"), "isotropic_2r2t": pd.load("isotropic_2r2t"),
           "geared_arm": robot_from_text(arm_urdf('<joint_coupling name="gear" joint="j2" with="j1" polycoef="0.1 -0.5 0.3" '
                                              'origin="0.2 0.05"/>'), "geared_arm"),
           "delta": pd.load("delta")}
    for name, loop in VARIANTS.items():
        out[name] = robot_from_text(base.urdf_text.replace(LOOP, loop).replace('name="fourbar"', f'name="{name}"', 1),
                                    name)
    return out


def _states(r, n=2, seed=0, closed=False):
    """Random (q, v): configurations near home, not closed (or closed, with consistent velocities)."""
    rng = np.random.default_rng(seed)
    out = [(pin.integrate(r.model, r.q_home, 0.3 * rng.normal(size=r.nv)), rng.normal(size=r.nv)) for _ in range(n)]
    if closed:
        rd = r.create_data()
        out = [(q, v) for q, v in ((closure.assemble(r, rd, q), v) for q, v in out)]
        out = [(q, v - np.linalg.pinv(closure.residual_and_jacobian(r, rd, q)[1]) @ closure.residual_and_jacobian(r, rd, q)[1] @ v)
               for q, v in out]
    return out


def _fourbar_loop(r, q, axes=(0, 1, 2)):
    """The four-bar's closure residual from the URDF's numbers: the rocker's point 0.8 along x minus the
    coupler's point 1.0 along x, in the coupler's anchor frame (axes: the rows kept)."""
    d = r.model.createData()
    pin.forwardKinematics(r.model, d, q)
    c, k = d.oMi[r.model.getJointId("coupler_joint")], d.oMi[r.model.getJointId("rocker_joint")]
    p1, p2 = c.act(np.array([1.0, 0, 0])), k.act(np.array([0.8, 0, 0]))
    return (c.rotation.T @ (p2 - p1))[list(axes)]


def test_the_residual_from_the_urdfs_numbers(robots):
    r = robots["fourbar"]
    for q, _ in _states(r):
        np.testing.assert_allclose(closure.residual(r, r.create_data(), q), _fourbar_loop(r, q), atol=1e-15)
    r = robots["masked"]  # the masked point's x and z rows, then the couplings' rows
    assert r.nc == 4 and [c.row for c in r.couplings] == [2, 3]
    for q, _ in _states(r):
        gear = (q[2] - 0.2) - (0.1 - 0.5 * (q[0] - 0.05) + 0.3 * (q[0] - 0.05) ** 2)
        hold = (q[1] - 0.1) - 0.4
        np.testing.assert_allclose(closure.residual(r, r.create_data(), q),
                                   np.concatenate([_fourbar_loop(r, q, (0, 2)), [gear, hold]]), atol=1e-15)
    r = robots["arm"]
    assert closure.residual(r, r.create_data(), np.zeros(2)).shape == (0,)


@pytest.mark.parametrize("name", ["fourbar", "masked", "revolute", "isotropic_2r2t", "arm", "geared_arm"])
def test_the_jacobian_and_the_drift_are_derivatives_of_the_residual(robots, name):
    """Everywhere for points and couplings; for welds on the constraint manifold (off it, Pinocchio's 6-D
    Jacobian is that of the relative twist, not the derivative of its error)."""
    r = robots[name]
    rd = r.create_data()
    for q, v in _states(r, closed=name == "isotropic_2r2t"):
        res, J = closure.residual_and_jacobian(r, rd, q)
        assert J.shape == (r.nc, r.nv)
        np.testing.assert_allclose(res, closure.residual(r, rd, q), atol=0)
        np.testing.assert_allclose(J, fd_closure_jacobian(r, q), rtol=1e-6, atol=1e-7)
        h = 1e-6  # drift = J_dot v = d(J v)/dt along v
        Jp = closure.residual_and_jacobian(r, rd, pin.integrate(r.model, q, h * v))[1]
        Jm = closure.residual_and_jacobian(r, rd, pin.integrate(r.model, q, -h * v))[1]
        np.testing.assert_allclose(closure.drift(r, rd, q, v), (Jp - Jm) @ v / (2 * h), rtol=1e-5, atol=1e-6)


def test_worst_closure_names_the_largest_loop_residual(robots):
    r = robots["delta"]
    res = np.zeros(r.nc)
    res[r.closures[2].rows] = [3.0, 0.0, 4.0]
    res[r.closures[4].rows] = [0.0, 4.9, 0.0]
    assert closure.worst_closure(r, res) == (r.closures[2].spec.name, 5.0)


def test_solve_closure_keeps_the_fixed_joints_and_closes_to_round_off(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    q0 = r.q_home + np.array([0.05, -0.1, 0.1])
    q = closure.solve_closure(r, rd, q0, tol=1e-6)  # polished to round-off beyond the tolerance asked
    assert q[0] == q0[0] and np.linalg.norm(closure.residual(r, rd, q)) < 1e-14
    np.testing.assert_array_equal(rd.q_warm, q)
    q[1] += 1.0
    assert rd.q_warm[1] != q[1]  # the warm start is a copy
    q = closure.solve_closure(r, rd, q0, fixed_v=[2])  # the rocker held instead of the crank
    assert q[2] == q0[2] and q[0] != q0[0] and np.linalg.norm(closure.residual(r, rd, q)) < 1e-14
    q = closure.solve_closure(r, rd, q0, tol=1e-30)  # accepted from 1e-10 whatever tol asks
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-14
    r = robots["geared_arm"]  # a coupling's row is solved too
    rd = r.create_data()
    q = closure.solve_closure(r, rd, [0.4, 0.0], fixed_v=[0])
    assert q[0] == 0.4 and q[1] == pytest.approx(0.2 + 0.1 - 0.5 * 0.35 + 0.3 * 0.35 ** 2, abs=1e-14)
    with pytest.raises(ClosureError) as e:  # both joints held: the coupling cannot be met, and is named
        closure.solve_closure(r, rd, [0.4, 0.0], fixed_v=[0, 1])
    assert str(e.value) == ("arm: loop closure did not converge after 60 iterations: ||r|| = 0.162; worst joint "
                            "coupling 'gear' residual 0.162")


def test_the_inputs_are_named(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    for call, name in ((lambda: closure.solve_closure(r, rd, [0.3]), "q0"),
                       (lambda: closure.drift(r, rd, [0.3], np.zeros(3)), "q"),
                       (lambda: closure.drift(r, rd, r.q_home, [0.0]), "v"),
                       (lambda: closure.residual(r, rd, [0.3]), "q")):
        with pytest.raises(pd.InputError) as e:
            call()
        assert str(e.value).startswith(f"{name}: expected a vector of length 3, got shape (1,)")


def test_solve_least_squares_counts_its_iterations(robots):
    r = robots["fourbar"]
    rd = r.create_data()
    fun = lambda x: closure.residual_and_jacobian(r, rd, x)  # noqa: E731
    q_closed = closure.solve_closure(r, rd, r.q_home)
    q, nr, it = closure.solve_least_squares(r, rd, q_closed, fun, np.array([1, 2]))
    assert nr < 1e-15 and it <= 3 and np.abs(q - q_closed).max() < 1e-14
    q0 = r.q_home + np.array([0.0, 0.3, -0.3])
    q, nr, it = closure.solve_least_squares(r, rd, q0, fun, np.array([1, 2]), max_iter=1)
    assert it == 1 and nr > 1e-6 and nr < np.linalg.norm(fun(q0)[0])
    q, nr, it = closure.solve_least_squares(r, rd, q0, fun, np.array([1, 2]))
    assert nr < 1e-15 and 3 < it < 60 and q[0] == q0[0]
    q, nr, it = closure.solve_least_squares(r, rd, q0, fun, np.array([1, 2]), tol=1e-3)
    assert nr < 1e-15  # polished past a loose tolerance
    short = robots["short"]
    srd = short.create_data()
    _, nr, it = closure.solve_least_squares(short, srd, short.q_home, lambda x: closure.residual_and_jacobian(
        short, srd, x), np.array([1, 2]))
    assert it == 60 and nr > 0.3  # the default max_iter, spent
    # more unknowns than rows, and more rows than unknowns: both damped solves close the loop
    for free in (np.arange(3), np.array([2])):
        fun2 = (lambda x: fun(x)) if len(free) == 3 else (lambda x: tuple(a[:1] for a in fun(x)))
        q, nr, _ = closure.solve_least_squares(r, rd, q0, fun2, free)
        assert nr < 1e-14, free


def test_a_loop_that_cannot_close(robots):
    r = robots["short"]
    rd = r.create_data()
    with pytest.raises(ClosureError) as e:
        closure.solve_closure(r, rd, r.q_home)
    m = re.fullmatch(r"short: loop closure did not converge after (\d+) iterations: \|\|r\|\| = ([0-9.e+-]+); "
                     r"worst loop 'loop' residual ([0-9.e+-]+) m", str(e.value))
    assert m, str(e.value)
    assert int(m[1]) == 60 and float(m[2]) == pytest.approx(float(m[3]), rel=1e-2)
    assert float(m[2]) >= 0.3 - 1e-3  # the best it can do: 1.0 - (0.3 + 0.2 + 0.1) = 0.4 at the stretched pose
    with pytest.raises(ClosureError, match=r"after 7 iterations"):
        closure.solve_closure(r, rd, r.q_home, max_iter=7)
    with pytest.raises(ClosureError) as e:
        closure.assemble(r, rd, restarts=2)
    assert str(e.value).startswith("short: loop closure did not converge after 200 iterations")
    assert str(e.value).endswith(" (assembling from home with every joint free, loop by loop and from 2 restarts)")
    with pytest.raises(ClosureError) as e:
        closure.assemble(r, rd, np.zeros(3), restarts=0)
    assert str(e.value).endswith(" (assembling from the given q with every joint free, loop by loop and from 0 restarts)")


def test_assemble_from_far_away(robots):
    """Every joint free: the four-bar from its aligned q = 0 (a restart), the Delta from a far configuration
    by closing loop after loop (no restart), the 2R2T robot's welds."""
    r = robots["fourbar"]
    rd = r.create_data()
    q = closure.assemble(r, rd, np.zeros(3))
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-12
    q = closure.assemble(r, rd)  # from home, already closed: home itself
    np.testing.assert_allclose(q, r.q_home, atol=1e-9)
    q0 = r.q_home + np.array([0.2, 0.5, -0.5])  # the crank moves too (the smallest correction)
    q = closure.assemble(r, rd, q0)
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-12 and abs(q[0] - q0[0]) > 1e-3
    r = robots["delta"]
    rd = r.create_data()
    rng = np.random.default_rng(0)
    rng.uniform(size=r.nv)
    q0 = pin.integrate(r.model, r.q_home, rng.uniform(-1.5, 1.5, r.nv))
    with pytest.raises(ClosureError):
        closure.solve_closure(r, rd, q0, fixed_v=[], max_iter=200)
    q = closure.assemble(r, rd, q0, restarts=0)
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-12
    r = robots["isotropic_2r2t"]
    rd = r.create_data()
    q = closure.assemble(r, rd, pin.integrate(r.model, r.q_home, rng.uniform(-0.5, 0.5, r.nv)))
    assert np.linalg.norm(closure.residual(r, rd, q)) < 1e-12


def _record(monkeypatch, name):
    """Wrap closure.<name>: the calls' (q, kwargs) are appended to the returned list."""
    calls, inner = [], getattr(closure, name)

    def wrapper(robot, rd, q, *args, **kwargs):
        calls.append((robot, rd, np.array(q, float), args, kwargs))
        return inner(robot, rd, q, *args, **kwargs)
    monkeypatch.setattr(closure, name, wrapper)
    return calls


def test_assemble_restarts_near_q0_up_to_restarts_times(robots, monkeypatch):
    """A loop that cannot close: the direct solve, the loop-by-loop one, then `restarts` seeded restarts,
    every joint turned by up to +-pi/2 from q0, the same ones each time."""
    r = robots["short"]
    runs = []
    for restarts in (30, 30, 4):
        calls = _record(monkeypatch, "solve_closure")
        with pytest.raises(ClosureError, match=f"from {restarts} restarts"):
            closure.assemble(r, r.create_data(), **({} if restarts == 30 else {"restarts": restarts}))
        monkeypatch.undo()
        assert len(calls) == restarts + 2  # direct, after the loops, then the restarts
        assert all(c[4]["fixed_v"] == [] for c in calls)
        runs.append(np.array([pin.difference(r.model, r.q_home, c[2]) for c in calls[2:]]))
    np.testing.assert_array_equal(runs[0], runs[1])  # seeded
    offsets = runs[0]
    assert np.abs(offsets).max() <= np.pi / 2 and offsets.min() < -np.pi / 3 and offsets.max() > np.pi / 3
    assert len(np.unique(offsets)) == offsets.size


def _stage_rows(r, monkeypatch, q0):
    """The residual rows each loop-by-loop stage of assemble closes (identified by value at q0)."""
    calls = _record(monkeypatch, "solve_least_squares")
    with pytest.raises(ClosureError):
        closure.assemble(r, r.create_data(), q0, max_iter=1, restarts=0)  # every stage one step: all of them run
    monkeypatch.undo()
    full = closure.residual(r, r.create_data(), q0)
    assert all(c[3][1].tolist() == list(range(r.nv)) for c in calls)  # every joint free, always
    out = []
    for robot, rd, _, (fun, _free), _ in calls[1:-1]:  # between the direct solve and the (re)start's
        sub = fun(q0)[0]
        out.append([int(np.flatnonzero(full == x)[0]) for x in sub])
    return out


def test_assemble_closes_the_anchor_points_loop_by_loop_then_the_frames(robots, monkeypatch):
    rng = np.random.default_rng(3)
    r = robots["isotropic_2r2t"]  # welds (6 rows): their points (3 rows) first
    q0 = pin.integrate(r.model, r.q_home, rng.normal(size=r.nv))
    points = [list(range(c.rows.start, c.rows.start + 3)) for c in r.closures]
    assert _stage_rows(r, monkeypatch, q0) == [sum(points[:k + 1], []) for k in range(len(points))] + [list(range(r.nc))]
    r = robots["delta"]  # points (3 rows): loop after loop
    q0 = pin.integrate(r.model, r.q_home, rng.normal(size=r.nv))
    loops = [list(range(c.rows.start, c.rows.stop)) for c in r.closures]
    assert _stage_rows(r, monkeypatch, q0) == [sum(loops[:k + 1], []) for k in range(len(loops))] + [list(range(r.nc))]
