"""Experiment `isotropic-2r2t`: the two 2R2T robots found by the synthesis, checked on the full models —
J against I4 (and the uncoupled robot's closed form) over the workspace, no parasitic motion, the screw
count against the closure Jacobian, inverse against forward dynamics with redundant closure rows, the
isotropic robot's conditioning next to Veloce's and the Gough-Stewart's, and computed-torque step
responses (a step on one output moves no other one on the isotropic robot)."""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ... import closure, controllers as ctl, dynamics, kinematics as K, registry, screws, simulation as S, trajectories as T
from ...nominal import ClosedChainModel
from ...plots import finish_figure, pyplot
from ...registry import load
from ...report import Context, Section
from ...viz import Viewer
from . import analytic

ROBOTS = ("isotropic_2r2t", "uncoupled_2r2t")
STEP_FROM = np.array([0.05, -0.05, 0.2, 0.3])  # pose of the step responses [m, m, rad, rad], ours


def workspace_poses(name, n, seed=0):
    """n uniform random poses in the robot's registered workspace box (task units)."""
    c, hw = (np.asarray(v, float) for v in registry.get(name).workspace)
    return c + np.random.default_rng(seed).uniform(-1, 1, (n, len(c))) * hw


def reference_jacobian(name, x):
    return np.eye(4) if name == "isotropic_2r2t" else analytic.uncoupled_jacobian(x)


def jacobian_check(name, n=1000, seed=0):
    """At n random workspace poses: IK, then J = J_x G from the closure Jacobian. Returns a dict with the
    largest ||J - J_ref||_2 (J_ref = I4, or the uncoupled closed form), the largest IK error against the
    closed form, the largest parasitic motion (|z - z0| of O' and the third XYZ Euler angle of the
    platform) and the condition numbers of J."""
    robot = load(name)
    rd = robot.create_data()
    ik = registry.get(name).closed_form("inverse_kinematics")
    z0 = float(registry.get(name).params()["z0"])
    err_j, err_ik, parasitic, euler, cond = 0.0, 0.0, 0.0, 0.0, []
    for x in workspace_poses(name, n, seed):
        qa, q = K.inverse_kinematics(robot, rd, x)
        J = K.actuated_jacobian(robot, rd, q)
        err_j = max(err_j, float(np.linalg.norm(J - reference_jacobian(name, x), 2)))
        err_ik = max(err_ik, float(np.abs(qa - ik(x)).max()))
        M = rd.data.oMf[robot.task_frame_id]
        a, b, c = Rotation.from_matrix(M.rotation).as_euler("XYZ")
        parasitic = max(parasitic, abs(M.translation[2] - z0), abs(c))
        euler = max(euler, abs(a - x[2]), abs(b - x[3]))
        sv = np.linalg.svd(J, compute_uv=False)
        cond.append(sv[0] / sv[-1])
    return {"poses": n, "max_norm_J_minus_ref": err_j, "max_ik_error": err_ik, "max_parasitic": parasitic,
            "max_euler_vs_task": euler, "cond": np.array(cond)}


def screw_count(name):
    """The screw module's count (limbs and loop matrix) next to the closure Jacobian's rank at home."""
    robot = load(name)
    rd = robot.create_data()
    q = closure.solve_closure(robot, rd, robot.q_home)
    lm = screws.limb_mobility(screws.robot_limbs(robot, rd, q))
    cc = screws.closure_mobility(robot, rd, q)
    return {"limbs": lm, "loop": cc, "closure_jacobian_mobility": K.mobility(robot, rd, q)}


def conditioning(name, n=50, seed=1):
    """cond(J) (sigma_max / sigma_min of the actuated Jacobian, mixed units) at n workspace poses."""
    robot = load(name)
    rd = robot.create_data()
    out = []
    for x in workspace_poses(name, n, seed):
        _, q = K.inverse_kinematics(robot, rd, x)
        sv = np.linalg.svd(K.actuated_jacobian(robot, rd, q), compute_uv=False)
        out.append(sv[0] / sv[-1])
    return np.array(out)


def dynamics_check(name, n=20, seed=2):
    """Inverse dynamics (null-space projection) against forward dynamics (Pinocchio's KKT with the
    redundant weld rows, proximal) at n random states: the largest |a_fd - a| on the actuated joints."""
    robot = load(name)
    rd = robot.create_data()
    rng = np.random.default_rng(seed)
    worst, tau_max = 0.0, 0.0
    for x in workspace_poses(name, n, seed):
        xd, xdd = rng.normal(0, 0.5, 4), rng.normal(0, 2.0, 4)
        res = dynamics.inverse_dynamics_task(robot, rd, x, xd, xdd)
        a = dynamics.forward_dynamics(robot, rd, res.q, res.v, dynamics.actuator_torque_vector(robot, res.tau_a))
        worst = max(worst, float(np.abs(a[robot.idx_va] - res.a[robot.idx_va]).max()))
        tau_max = max(tau_max, float(np.abs(res.tau_a).max()))
    return {"states": n, "max_acc_error": worst, "max_tau": tau_max}


def step_response(name, output=2, step=0.1, duration=0.4, dt=1e-3, gains=(400.0, 40.0)):
    """Joint-space computed torque (the plant's own model) from STEP_FROM, the reference stepping by
    `step` on one output at t = 0 (its actuated reference by the closed-form IK). Returns (t, X (N, 4) the
    platform's outputs, X_ref (4,) the target, the largest move of the other outputs)."""

    robot = load(name)
    ik = registry.get(name).closed_form("inverse_kinematics")
    n = int(round(duration / dt))
    target = STEP_FROM.copy()
    target[output] += step
    t = np.arange(n) * dt
    X = np.tile(target, (n, 1))
    Z = np.zeros((n, 4))
    ref = T.ActuatedReference(t, X, Z, Z, np.tile(ik(target), (n, 1)), Z, Z)
    rd = robot.create_data()
    _, q0 = K.inverse_kinematics(robot, rd, STEP_FROM)
    c = ctl.create("computed_torque", {"Kp": gains[0], "Kd": gains[1]}, 4, dt, ClosedChainModel(load(name)))
    log = S.simulate(robot, c, ref, S.SimulationOptions(dt_control=dt), q0=q0, v0=np.zeros(robot.nv))
    Xs = log["x"]
    others = [k for k in range(4) if k != output]
    return log.t, Xs, target, float(np.abs(Xs[:, others] - STEP_FROM[others]).max())


def section(ctx: Context) -> Section:
    """The report's section (see the module docstring)."""

    n_j = 1000 if ctx.full else 200
    parts, summary = [], {}
    rows = []
    for name in ROBOTS:
        jc, sc = jacobian_check(name, n_j), screw_count(name)
        dc = dynamics_check(name, 20 if ctx.full else 8)
        rows.append([name, n_j, f"{jc['max_norm_J_minus_ref']:.2e}", f"{jc['max_ik_error']:.2e}",
                     f"{jc['max_parasitic']:.1e}", f"{jc['cond'].min():.4g} – {jc['cond'].max():.4g}",
                     f"{sc['limbs'].mobility} / {sc['loop'].mobility} / {sc['closure_jacobian_mobility']}",
                     f"{sc['loop'].redundant} rows ({sc['limbs'].redundant} wrenches)",
                     f"{dc['max_acc_error']:.1e}"])
        summary[name] = {"max_norm_J_minus_ref": jc["max_norm_J_minus_ref"], "max_parasitic": jc["max_parasitic"],
                         "cond_range": [float(jc["cond"].min()), float(jc["cond"].max())],
                         "mobility_limbs": sc["limbs"].mobility, "mobility_loop": sc["loop"].mobility,
                         "mobility_closure_jacobian": sc["closure_jacobian_mobility"],
                         "redundant_rows": sc["loop"].redundant, "id_fd_max_acc_error": dc["max_acc_error"]}
    parts.append(ctx.para(
        "The two robots of the synthesis as full models (models/isotropic_2r2t, models/uncoupled_2r2t): limbs 1-3 "
        "shared, P_x-P_y-U and P_y-P_x-U meeting at O' (the force along z and the couple; limb 2 repeats limb 1's "
        "constraints), R_x-P_x-P_y-P_z-R_y with the alpha motor on the base (the couple again). Limb 4 is the one "
        "limb changed: P_z-P_x-P_y-U at O' - 0.15 m x' with a base motor (uncoupled: beta from "
        "q4 = d4 sin(beta) cos(alpha), a triangular J), or R_x-R_y-P_x-P_y-P_z with the R_y motor on the passive "
        "R_x link (fully isotropic). The tree is limb 1 carrying the platform; limbs 2-4 close on it with welds. "
        "J = J_x G is computed from the closure Jacobian at poses solved by the general IK."))
    parts.append(ctx.table(
        ["robot", "poses", "max ||J - J_ref||₂ (I4 / closed form)", "max |q_a - closed-form IK|",
         "max parasitic (|z - z0| m, 3rd Euler angle rad)", "cond J over the poses",
         "mobility: limbs' screws / loop screws / closure Jacobian", "redundant closure rows", "ID vs FD max |Δa|"],
        rows, "J over the workspace box (|x|, |y| ≤ 0.15 m, |alpha|, |beta| ≤ 30°), screws, dynamics"))
    # conditioning against the coupled robots of the toolkit
    n_c = 100 if ctx.full else 30
    conds = {name: conditioning(name, n_c) for name in ("isotropic_2r2t", "uncoupled_2r2t", "veloce", "gough_stewart")}
    summary["cond"] = {k: [float(v.min()), float(np.median(v)), float(v.max())] for k, v in conds.items()}
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.6), dpi=100)
    ax.boxplot(list(conds.values()), tick_labels=list(conds), whis=(0, 100))
    ax.set_yscale("log")
    ax.set_ylabel("cond J (σmax / σmin)")
    ax.set_title(f"Conditioning of J over each robot's workspace box ({n_c} random poses)")
    ax.grid(True, alpha=0.3)
    png = finish_figure(fig, ctx.out_dir / "cond_J.png")
    parts.append(ctx.table(["robot", "min cond J", "median", "max"],
                           [[k, *[f"{x:.4g}" for x in v]] for k, v in summary["cond"].items()],
                           "cond J (mixed units for Veloce, m and rad, and the Gough-Stewart, m and rad)"))
    parts.append(ctx.figure(png, "cond J over the workspace: 1 everywhere for the isotropic robot"))
    # decoupled control
    parts.append(ctx.para(
        "Why isotropy matters for control: with J = I4 each output is one motor, so the task-space and joint-space "
        "problems are the same, a joint-space law is a task-space law, the error dynamics of each output are set "
        "by its own loop, and the accuracy and force transmission are the same everywhere in the workspace. "
        "Below, joint-space computed torque (the plant's own model, Kp = 400, Kd = 40) with a 0.1 rad step on the "
        "alpha output from (0.05, -0.05, 0.2, 0.3): on the isotropic robot the other outputs stay put to the "
        "simulation's precision; on the uncoupled robot the step needs both the alpha and the beta motors "
        "(J is triangular) and beta leaves its value during the transient."))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6), dpi=100)
    steps = {}
    for name, style in zip(ROBOTS, ("-", "--")):
        t, X, target, moved = step_response(name, 2, 0.1, 0.3 if not ctx.full else 0.5)
        steps[name] = moved
        ax1.plot(t, X[:, 2] - STEP_FROM[2], style, label=name)
        others = np.abs(np.delete(X - STEP_FROM, 2, axis=1)).max(axis=1)
        ax2.semilogy(t[1:], np.maximum(others[1:], 1e-12), style, label=f"{name} (max {moved:.1e})")
    ax1.set_title("step of 0.1 rad on alpha: alpha - alpha0")
    ax1.set_ylabel("[rad]")
    ax2.set_title("the other outputs: max |x - x0|, |y - y0|, |beta - beta0|")
    ax2.set_ylabel("[m, rad]")
    for ax in (ax1, ax2):
        ax.set_xlabel("t [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    png = finish_figure(fig, ctx.out_dir / "ctc_step_alpha.png")
    summary["step_other_outputs_max"] = steps
    parts.append(ctx.figure(png, "Computed-torque response to a step on alpha"))
    # meshcat: the isotropic robot along its registered sine path
    robot = load("isotropic_2r2t")
    traj = registry.trajectory("isotropic_2r2t", "sine")
    ts = np.linspace(0, 2.0, 81)
    ref = T.sample_actuated(robot, robot.create_data(), traj, ts)
    with Viewer(robot) as v:
        z0 = float(registry.get("isotropic_2r2t").params()["z0"])
        v.draw_path(np.column_stack([ref.x[:, :2], np.full(len(ts), z0)]), "desired")
        nf = v.animate(ref.q, ts, speed=1.0)
        parts.append(ctx.viewer_page(v, "isotropic_2r2t_sine.html",
                                     f"The isotropic robot along its sine path, real time, {nf} frames"))
    return Section("".join(parts), summary)
