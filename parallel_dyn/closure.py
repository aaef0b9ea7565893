"""Loop-closure residual, its Jacobian, and the damped-Newton closure solver.

Residual convention (Pinocchio's new constraint family): for each closure, the position of anchor 2
minus anchor 1, expressed in anchor 1's frame [m] (a weld adds the orientation error [rad]; a masked
point keeps the rows of its axes, `Robot.closure_rows`).
`J_c = d r / d v` (nc x nv), so `J_c v = 0` on the constraint manifold (a weld's rows are that derivative
on the manifold only: off it Pinocchio's 6-D rows are the Jacobian of the relative twist).
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import ClosureError
from .robot import Robot, RobotData, check_data
from .validate import vector


def residual(robot: Robot, rd: RobotData, q) -> np.ndarray:
    """Stacked closure residual r(q) (nc,): the closures' rows, then the joint couplings'."""
    check_data(robot, rd)
    pin.forwardKinematics(robot.model, rd.data, vector(q, robot.nq, "q"))
    return _stack(robot, rd, q)


def _stack(robot, rd, q, quantity="constraint_position_error", v=None):
    """calc() every constraint on the current kinematics and stack one of its error terms, then the
    joint couplings' (their residual, or their drift J_dot v when `v` is given)."""
    if robot.nc == 0:
        return np.zeros(0)
    out = []
    for cm, cd in zip(robot.constraint_models, rd.constraint_datas):
        cm.calc(robot.model, rd.data, cd)
        out.append(getattr(cd.extract(), quantity))
    rows = np.concatenate(out) if out else np.zeros(0)
    if robot.closure_rows is not None:  # a masked point's axes
        rows = rows[robot.closure_rows]
    if robot.couplings:
        rows = np.concatenate([rows, [c.residual(q) if v is None else
                                      (-c.curvature(q) * v[c.iv_with] ** 2 if c.iv_with >= 0 else 0.0)
                                      for c in robot.couplings]])
    return rows


def residual_and_jacobian(robot: Robot, rd: RobotData, q):
    """(r (nc,), J_c (nc, nv)) at q. Leaves joint placements and Jacobians computed in rd.data."""
    check_data(robot, rd)  # (an identity test on the way of every solver iteration)
    pin.computeJointJacobians(robot.model, rd.data, q)
    r = _stack(robot, rd, q)  # calc() must precede the Jacobian (pinocchio-4.1-notes, pitfall 3)
    if robot.nc == 0:
        return r, np.zeros((0, robot.nv))
    J = np.zeros((robot.nc, robot.nv))
    if len(robot.constraint_models):
        Jm = pin.getConstraintsJacobian(robot.model, rd.data, robot.constraint_models, rd.constraint_datas)
        if robot.closure_rows is not None:  # a masked point's axes
            Jm = Jm[robot.closure_rows]
        if not robot.couplings:
            return r, Jm
        J[:len(Jm)] = Jm
    for c in robot.couplings:
        J[c.row, c.iv] = 1.0
        if c.iv_with >= 0:
            J[c.row, c.iv_with] -= c.slope(q)
    return r, J


def drift(robot: Robot, rd: RobotData, q, v) -> np.ndarray:
    """The closure acceleration drift J_c_dot v (nc,): J_c a + J_c_dot v = 0 on the manifold."""
    check_data(robot, rd)
    pin.forwardKinematics(robot.model, rd.data, vector(q, robot.nq, "q"), vector(v, robot.nv, "v"), np.zeros(robot.nv))
    return _stack(robot, rd, q, "constraint_acceleration_error", v)


def worst_closure(robot: Robot, r) -> tuple[str, float]:
    """Name and residual norm of the closure, or joint coupling, with the largest residual (of a robot
    with constraint rows)."""
    named = [(c.spec.name, np.linalg.norm(r[c.rows])) for c in robot.closures]
    named += [(c.spec.name, abs(r[c.row])) for c in robot.couplings]
    k = int(np.argmax([n for _, n in named]))
    return named[k][0], float(named[k][1])


def solve_least_squares(robot: Robot, rd: RobotData, q0, fun, free_v, tol=1e-12, max_iter=60):
    """Levenberg-Marquardt on a stacked residual `fun(q) -> (r, J)` over the velocity indices `free_v`.

    Damped least squares handles redundant (rank-deficient) rows. Steps are applied with
    `pin.integrate`, so floating joints stay on SE(3). Returns (q, ||r||, iterations).
    """
    q = np.array(q0, dtype=float)
    r, J = fun(q)
    nr = np.linalg.norm(r)
    lam = 1e-8
    polish = 0
    for it in range(max_iter):
        if nr <= tol:
            # A few extra Newton steps take the residual to round-off level: derivatives by finite
            # differences of solved configurations then stay accurate.
            if polish == 3 or nr < 1e-15:
                return q, nr, it
            polish += 1
        Jf = J[:, free_v]
        # Solve in the smaller of the two spaces
        if Jf.shape[0] <= Jf.shape[1]:
            A = Jf @ Jf.T
            A[np.diag_indices_from(A)] += lam * (1.0 + np.diag(A))
            step_f = -Jf.T @ np.linalg.solve(A, r)
        else:
            A = Jf.T @ Jf
            A[np.diag_indices_from(A)] += lam * (1.0 + np.diag(A))
            step_f = -np.linalg.solve(A, Jf.T @ r)
        dv = np.zeros(robot.nv)
        dv[free_v] = step_f
        qn = pin.integrate(robot.model, q, dv)
        rn, Jn = fun(qn)
        nrn = np.linalg.norm(rn)
        if np.isfinite(nrn) and nrn < nr:
            q, r, J, nr = qn, rn, Jn, nrn
            lam = max(lam * 0.1, 1e-14)
        elif nr <= tol:
            return q, nr, it  # polishing stopped improving
        else:
            lam *= 10.0
            if lam > 1e8:
                break
    return q, nr, max_iter


def solve_closure(robot: Robot, rd: RobotData, q0, fixed_v=None, tol=1e-12, max_iter=60):
    """Complete a configuration: keep the velocity coordinates `fixed_v` (default: the actuated
    joints) at their values in q0 and solve the passive joints so that every loop closes.

    Raises ClosureError naming the loop with the largest residual when it does not converge. From far
    away (q = 0 of an imported robot), `assemble` lets the actuated joints move too.
    """
    check_data(robot, rd)
    q0 = vector(q0, robot.nq, "q0")
    fixed_v = robot.idx_va if fixed_v is None else np.asarray(fixed_v, dtype=int)
    free_v = np.setdiff1d(np.arange(robot.nv), fixed_v)
    q, nr, it = solve_least_squares(robot, rd, q0, lambda x: residual_and_jacobian(robot, rd, x), free_v,
                                    tol=tol, max_iter=max_iter)
    if not nr <= max(tol, 1e-10):  # (a robot without constraint rows has nr = 0)
        name, worst = worst_closure(robot, residual(robot, rd, q))
        where = (f"loop {name!r} residual {worst:.3g} m" if any(c.spec.name == name for c in robot.closures)
                 else f"joint coupling {name!r} residual {worst:.3g}")
        raise ClosureError(f"{robot.name}: loop closure did not converge after {it} iterations: "
                           f"||r|| = {nr:.3g}; worst {where}")
    rd.q_warm = q.copy()
    return q


def assemble(robot: Robot, rd: RobotData, q0=None, tol=1e-12, max_iter=200, restarts=30):
    """An assembled configuration near q0 (default: the robot's `<home>`, or q = 0): every joint, the
    actuated ones too, may move (`solve_closure` with `fixed_v=[]`; damped least squares takes the
    smallest correction). For a robot whose q = 0 is far from closing: when the direct solve stalls in a
    local minimum, the anchor points are closed one loop more at a time, then the whole frames, and then
    up to `restarts` seeded restarts near q0. Raises ClosureError."""
    q0 = robot.q_home if q0 is None else q0
    try:
        return solve_closure(robot, rd, q0, fixed_v=[], tol=tol, max_iter=max_iter)
    except ClosureError as e:
        first = e
    full = lambda x: residual_and_jacobian(robot, rd, x)  # noqa: E731
    pos = np.concatenate([np.arange(c.rows.start, c.rows.stop)[:3] if c.rows.stop - c.rows.start == 6
                          else np.arange(c.rows.start, c.rows.stop) for c in robot.closures])
    q = np.array(q0, float)
    # the anchor points first (fewer local minima than whole frames), loop by loop, then the frames
    for rows in [pos[pos < c.rows.stop] for c in robot.closures] + [np.arange(robot.nc)]:
        def fun(x, rows=rows):
            r, J = full(x)
            return r[rows], J[rows]
        q, _, _ = solve_least_squares(robot, rd, q, fun, np.arange(robot.nv), tol=tol, max_iter=max_iter)
    rng = np.random.default_rng(0)  # seeded: the same assembly every time
    for _ in range(restarts + 1):
        try:
            return solve_closure(robot, rd, q, fixed_v=[], tol=tol, max_iter=max_iter)
        except ClosureError:
            # a local minimum: restart from home with every joint turned by up to +-pi/2
            q = pin.integrate(robot.model, np.array(q0, float), rng.uniform(-np.pi / 2, np.pi / 2, robot.nv))
    else:
        raise ClosureError(f"{first} (assembling from {'home' if q0 is robot.q_home else 'the given q'} with every "
                           f"joint free, loop by loop and from {restarts} restarts)") from None
