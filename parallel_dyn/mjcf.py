"""MJCF export: a MuJoCo model of a described robot, and Pinocchio <-> MuJoCo state conversions.

The MuJoCo model is written from the same `Robot` (the URDF tree with its closures cut, fixed links
merged into their parent joint's body):

* one MuJoCo body per Pinocchio joint, named after the joint's child link, placed at
  `model.jointPlacements[j]` in its parent joint's body (nested as `model.parents`); the body frame is
  the Pinocchio joint frame, so every placement in the Pinocchio model carries over unchanged;
* the body's `<inertial>` is `model.inertias[j]` (mass, CoM `lever`, full inertia about the CoM);
* its joint: `hinge` for RX/RY/RZ/RevoluteUnaligned/RevoluteUnbounded*, `slide` for PX/PY/PZ/
  PrismaticUnaligned, `ball` for Spherical, `free` for the free-flyer; the description's `<armature>`
  (which Pinocchio's mass matrix includes), the joint springs and dampers (`<spring>`, `<dynamics
  damping>`: stiffness, springref, damping), the dry friction (`<dynamics friction>`) as frictionloss
  (MuJoCo's holds a joint at rest up to it, ours is the smoothed -Fc tanh(v / v_smooth): they differ
  near rest), tendon transmissions as fixed tendons and joint couplings as joint equalities; no limits
  (Pinocchio's `constraintDynamics` has none);
* visual geoms from the URDF primitives (box, cylinder, sphere, capsule), `contype = conaffinity = 0`
  and contacts disabled: nothing collides;
* sites at the closure anchors and one `<equality>` per Pinocchio constraint model: `connect` (site1,
  site2) for a spherical closure, `weld` for a weld, two `connect`s `axis_length` apart on the z axis for
  a revolute closure (the same two points as `Robot.anchor_pairs`); a site `task` at the task frame;
* one `<motor>` per actuated joint, in actuated order, with gear = the transmission's mechanicalReduction n,
  so `data.ctrl = robot.motor_efforts(tau_a)` = tau_a / n (tau_a itself for n = 1, every shipped robot);
  `ctrlrange` is the URDF effort limit / n when `ctrl_limits` is set and the limit is finite;
* gravity (0, 0, -9.81), timestep 1e-4 s, `implicitfast` integrator (MuJoCo's recommended default; with
  no joint damping and no velocity-dependent actuators it is semi-implicit Euler, the scheme of
  `simulation.py`); pass integrator="RK4" for the 4th-order scheme of `dynamics.simulate_passive`;
* a keyframe `home`: the closure-solved home configuration (`mj_resetDataKeyframe(m, d, 0)`).

Massless bodies. MuJoCo refuses a moving body with mass or inertia below mjMINVAL (1e-15), which the
universal-joint crosses (and the massless bodies of simplified nominal models) are in the Pinocchio model.
They get `MIN_MASS` = 1e-9 kg at the body origin and the isotropic inertia `MIN_INERTIA` = 1e-12 kg m^2.
Measured effect (tests/test_mjcf.py): the joint-space mass matrix changes by at most 4e-10 of its largest
entry on the shipped robots (asserted < 1e-7) and equals `pin.crba` of a Pinocchio model with the same
additions to round-off; the 0.5 s trajectories agree with ours to 2e-8 rad with stiff closures, so the
additions matter less than that.

Closure stiffness. MuJoCo's equality constraints are soft: the constraint acceleration is driven to
a_ref = -b J v - k r, blended with the unconstrained one by the impedance d (regularisation
(1 - d)/d times the constraint-space inverse inertia). solimp d0 = dwidth = 0.9999 is MuJoCo's maximum
(the stiffest), constant in the violation. solref = (timeconst, dampratio) = (0.002 s, 1) gives
k = 1/(d tc)^2 = 2.5e5 s^-2 and b = 2/(d tc) = 1000 s^-1, critically damped: a closure error decays
in ~10 ms. (0.01, 1) would be exactly our simulator's Baumgarte (1e4, 200), but the stiffer value
makes MuJoCo's residual softness matter less: against our RK4 solution the 0.5 s trajectories differ by
4e-6 rad with (0.01, 1), 1.3e-7 with (0.002, 1), 2e-8 with (0.0005, 1) on the 24-row
parallelogram robot of the book (tests/test_mjcf.py).
0.002 s stays >= 2 timesteps (MuJoCo's stability floor, `refsafe`) for any timestep up to 1 ms.
Caveat: MuJoCo's constraint model leaves out the J_dot v term and regularises by (1 - d)/d diag(A), so the
*instantaneous* qacc right after setting a closed state differs from ours (by up to ~20 % on that robot at
rest); the stiff a_ref pulls the motion back onto the closure within a few ms, which is why trajectories
agree to 1e-7. Compare trajectories, not single mj_forward accelerations.

State conversions (`qpos_from_pin`, `qvel_from_pin`, `qacc_from_pin`, `q_from_mujoco`, `v_from_mujoco`;
pass the MjModel to map joints by name, else the XML order of `to_mjcf` is used, the same by construction): quaternions are x y z w in Pinocchio and w x y z in MuJoCo; a Pinocchio free-flyer velocity is
(linear, angular) of the joint frame in the joint frame, a MuJoCo free-joint qvel is the linear velocity of
the body origin in the world frame followed by the angular velocity in the body frame, so the linear part
is rotated by the body orientation. Free-joint qpos is the body's world pose: jointPlacement * M(q).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import closure, dynamics
from .errors import DescriptionError, InputError, UnderactuatedError
from .registry import load
from .robot import Robot

MIN_MASS = 1e-9  # [kg] mass given to massless bodies (MuJoCo needs > 1e-15)
MIN_INERTIA = 1e-12  # [kg m^2] isotropic inertia given to bodies with a zero principal inertia
DEFAULT_SOLREF = (0.002, 1.0)  # (timeconst [s], dampratio): Baumgarte (2.5e5, 1000) with d = 0.9999
DEFAULT_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
DEFAULT_TIMESTEP = 1e-4

_HINGE_AXES = {"RX": (1, 0, 0), "RY": (0, 1, 0), "RZ": (0, 0, 1)}
_SLIDE_AXES = {"PX": (1, 0, 0), "PY": (0, 1, 0), "PZ": (0, 0, 1)}


def quoteattr(s: str) -> str:
    """`s` as a quoted XML attribute value: xml.sax.saxutils.quoteattr's rules (a test compares them), here
    because saxutils imports urllib.request and ssl, 20 ms at the start of every command."""
    s = s.replace("&", "&amp;").replace(">", "&gt;").replace("<", "&lt;")
    s = s.replace("\n", "&#10;").replace("\r", "&#13;").replace("\t", "&#9;")
    if '"' not in s:
        return f'"{s}"'
    return f"'{s}'" if "'" not in s else '"' + s.replace('"', "&quot;") + '"'


# --- joint layout ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Joint:
    jid: int  # Pinocchio joint id
    name: str
    kind: str  # 'hinge', 'slide', 'hinge_unbounded', 'ball', 'free'
    axis: tuple  # hinge/slide axis in the joint frame
    idx_q: int
    idx_v: int
    qadr: int  # MuJoCo qpos address
    vadr: int  # MuJoCo dof address


def _joint_kind(jm):
    short = jm.shortname()
    key = short.replace("JointModel", "")
    if key in _HINGE_AXES:
        return "hinge", _HINGE_AXES[key]
    if key in _SLIDE_AXES:
        return "slide", _SLIDE_AXES[key]
    if key in ("RUBX", "RUBY", "RUBZ"):
        return "hinge_unbounded", _HINGE_AXES["R" + key[-1]]
    if key == "RevoluteUnaligned":
        return "hinge", tuple(float(a) for a in jm.extract().axis)
    if key == "RevoluteUnboundedUnaligned":  # (its binding has no `axis`: the angular part of its motion subspace)
        jd = jm.createData()
        jm.calc(jd, np.array([1.0, 0.0]))
        return "hinge_unbounded", tuple(float(a) for a in np.asarray(jd.S).ravel()[3:])
    if key == "PrismaticUnaligned":
        return "slide", tuple(float(a) for a in jm.extract().axis)
    if key == "FreeFlyer":
        return "free", (0, 0, 0)
    if key == "Spherical":
        return "ball", (0, 0, 0)
    raise DescriptionError(f"MJCF export: joint type {short} is not supported")


_NQ = {"hinge": 1, "slide": 1, "hinge_unbounded": 1, "ball": 4, "free": 7}
_NV = {"hinge": 1, "slide": 1, "hinge_unbounded": 1, "ball": 3, "free": 6}


def _children(model):
    ch = {j: [] for j in range(model.njoints)}
    for j in range(1, model.njoints):
        ch[model.parents[j]].append(j)
    return ch


def _preorder(model):
    """Joint ids in the order of the written XML (depth first, children by increasing id)."""
    ch, out = _children(model), []

    def visit(j):
        for c in ch[j]:
            out.append(c)
            visit(c)
    visit(0)
    return out


def joint_layout(robot: Robot, mj_model=None) -> list[_Joint]:
    """Pinocchio joints with their MuJoCo qpos/dof addresses. With `mj_model` the addresses are looked
    up by joint name; without it they follow the XML order written by `to_mjcf` (MuJoCo numbers joints
    in depth-first body order)."""
    m = robot.model
    out, qadr, vadr = [], 0, 0
    for j in _preorder(m):
        jm = m.joints[j]
        kind, axis = _joint_kind(jm)
        if mj_model is not None:
            mj = mj_model.joint(m.names[j])
            qa, va = int(mj.qposadr[0]), int(mj.dofadr[0])
        else:
            qa, va = qadr, vadr
        out.append(_Joint(j, m.names[j], kind, axis, jm.idx_q, jm.idx_v, qa, va))
        qadr += _NQ[kind]
        vadr += _NV[kind]
    return out


def _layout_sizes(layout):
    return sum(_NQ[j.kind] for j in layout), sum(_NV[j.kind] for j in layout)


# --- state conversions -------------------------------------------------------------------------------
def _free_pose(robot, jnt, q):
    """World placement of a free-flyer joint frame (its parent must be the universe)."""
    M = pin.XYZQUATToSE3(q[jnt.idx_q:jnt.idx_q + 7])
    return robot.model.jointPlacements[jnt.jid] * M


def _wxyz(R):
    x, y, z, w = pin.Quaternion(R).coeffs()
    return np.array([w, x, y, z])


def qpos_from_pin(robot: Robot, q, mj_model=None) -> np.ndarray:
    """MuJoCo qpos of the exported model from a Pinocchio configuration q."""
    q = np.asarray(q, float)
    if q.shape != (robot.nq,):
        raise InputError(f"q: expected a vector of length {robot.nq}, got shape {q.shape}")
    layout = joint_layout(robot, mj_model)
    qpos = np.zeros(_layout_sizes(layout)[0])
    for j in layout:
        if j.kind in ("hinge", "slide"):
            qpos[j.qadr] = q[j.idx_q]
        elif j.kind == "hinge_unbounded":
            qpos[j.qadr] = np.arctan2(q[j.idx_q + 1], q[j.idx_q])
        elif j.kind == "ball":
            x, y, z, w = q[j.idx_q:j.idx_q + 4]
            qpos[j.qadr:j.qadr + 4] = (w, x, y, z)
        else:
            M = _free_pose(robot, j, q)
            qpos[j.qadr:j.qadr + 3] = M.translation
            qpos[j.qadr + 3:j.qadr + 7] = _wxyz(M.rotation)
    return qpos


def qvel_from_pin(robot: Robot, q, v, mj_model=None) -> np.ndarray:
    """MuJoCo qvel from a Pinocchio state (q, v): free-joint linear velocity rotated to the world frame."""
    q, v = np.asarray(q, float), np.asarray(v, float)
    layout = joint_layout(robot, mj_model)
    qvel = np.zeros(_layout_sizes(layout)[1])
    for j in layout:
        n = _NV[j.kind]
        seg = v[j.idx_v:j.idx_v + n]
        if j.kind == "free":
            R = _free_pose(robot, j, q).rotation
            qvel[j.vadr:j.vadr + 3] = R @ seg[:3]
            qvel[j.vadr + 3:j.vadr + 6] = seg[3:]
        else:
            qvel[j.vadr:j.vadr + n] = seg
    return qvel


def qacc_from_pin(robot: Robot, q, v, a, mj_model=None) -> np.ndarray:
    """MuJoCo qacc from a Pinocchio (q, v, a): a free joint's linear part is the world-frame acceleration
    of the body origin, R (a_lin + omega x v_lin)."""
    q, v, a = (np.asarray(x, float) for x in (q, v, a))
    layout = joint_layout(robot, mj_model)
    qacc = np.zeros(_layout_sizes(layout)[1])
    for j in layout:
        n = _NV[j.kind]
        seg = a[j.idx_v:j.idx_v + n]
        if j.kind == "free":
            R = _free_pose(robot, j, q).rotation
            vl, w = v[j.idx_v:j.idx_v + 3], v[j.idx_v + 3:j.idx_v + 6]
            qacc[j.vadr:j.vadr + 3] = R @ (seg[:3] + np.cross(w, vl))
            qacc[j.vadr + 3:j.vadr + 6] = seg[3:]
        else:
            qacc[j.vadr:j.vadr + n] = seg
    return qacc


def q_from_mujoco(robot: Robot, qpos, mj_model=None) -> np.ndarray:
    """Pinocchio configuration q from a MuJoCo qpos."""
    qpos = np.asarray(qpos, float)
    m = robot.model
    q = pin.neutral(m)
    for j in joint_layout(robot, mj_model):
        if j.kind in ("hinge", "slide"):
            q[j.idx_q] = qpos[j.qadr]
        elif j.kind == "hinge_unbounded":
            q[j.idx_q:j.idx_q + 2] = np.cos(qpos[j.qadr]), np.sin(qpos[j.qadr])
        elif j.kind == "ball":
            w, x, y, z = qpos[j.qadr:j.qadr + 4]
            q[j.idx_q:j.idx_q + 4] = (x, y, z, w)
        else:
            w, x, y, z = qpos[j.qadr + 3:j.qadr + 7]
            oM = pin.XYZQUATToSE3(np.r_[qpos[j.qadr:j.qadr + 3], x, y, z, w])
            q[j.idx_q:j.idx_q + 7] = pin.SE3ToXYZQUAT(m.jointPlacements[j.jid].inverse() * oM)
    return q


def v_from_mujoco(robot: Robot, qpos, qvel, mj_model=None) -> np.ndarray:
    """Pinocchio velocity v from a MuJoCo state (qpos, qvel)."""
    qpos, qvel = np.asarray(qpos, float), np.asarray(qvel, float)
    v = np.zeros(robot.nv)
    for j in joint_layout(robot, mj_model):
        n = _NV[j.kind]
        seg = qvel[j.vadr:j.vadr + n]
        if j.kind == "free":
            w, x, y, z = qpos[j.qadr + 3:j.qadr + 7]
            R = pin.Quaternion(w, x, y, z).normalized().matrix()
            v[j.idx_v:j.idx_v + 3] = R.T @ seg[:3]
            v[j.idx_v + 3:j.idx_v + 6] = seg[3:]
        else:
            v[j.idx_v:j.idx_v + n] = seg
    return v


def velocity_transform(robot: Robot, q, mj_model=None) -> np.ndarray:
    """T (nv, nv) with v_pin = T qvel at configuration q (so M_mujoco = T^T M_pin T)."""
    qpos = qpos_from_pin(robot, q, mj_model)
    return np.column_stack([v_from_mujoco(robot, qpos, e, mj_model) for e in np.eye(robot.nv)])


# --- XML writer --------------------------------------------------------------------------------------
def _f(x):
    return " ".join(repr(float(a)) for a in np.atleast_1d(x))


def _a(**kw):
    return " ".join(f"{k}={quoteattr(str(v))}" for k, v in kw.items())


def _body_names(robot):
    """MuJoCo body name of each Pinocchio joint: the first BODY frame (link) attached to it."""
    m, names = robot.model, {}
    for f in m.frames:
        if f.type == pin.FrameType.BODY and f.parentJoint not in names:
            names[f.parentJoint] = f.name
    used = set()
    for j in range(m.njoints):
        n = names.get(j, m.names[j])
        if n in used or j == 0:
            n = m.names[j] if j else "world"
        names[j] = n
        used.add(n)
    return names


def _inertial(I):
    mass = float(I.mass)
    C = np.array(I.inertia, float)
    if mass < MIN_MASS:
        mass, lever = MIN_MASS, np.zeros(3)
    else:
        lever = np.array(I.lever, float)
    if np.linalg.eigvalsh(C).min() < MIN_INERTIA:
        C = C + MIN_INERTIA * np.eye(3)
    full = (C[0, 0], C[1, 1], C[2, 2], C[0, 1], C[0, 2], C[1, 2])
    return mass, lever, full


def mujoco_inertias(robot: Robot):
    """[(mass, lever, 3x3 inertia about the CoM)] per Pinocchio joint 1..njoints-1, as exported."""
    out = []
    for j in range(1, robot.model.njoints):
        mass, lever, f = _inertial(robot.model.inertias[j])
        C = np.array([[f[0], f[3], f[4]], [f[3], f[1], f[5]], [f[4], f[5], f[2]]])
        out.append((mass, lever, C))
    return out


def _geoms(robot, jid, indent):
    lines = []
    for g in robot.visual_model.geometryObjects:
        if g.parentJoint != jid:
            continue
        geo, M = g.geometry, g.placement
        kind = type(geo).__name__
        if kind == "Box":
            t, size = "box", np.asarray(geo.halfSide)
        elif kind == "Cylinder":
            t, size = "cylinder", [geo.radius, geo.halfLength]
        elif kind == "Sphere":
            t, size = "sphere", [geo.radius]
        elif kind == "Capsule":
            t, size = "capsule", [geo.radius, geo.halfLength]
        else:
            continue  # meshes and other shapes are not exported
        rgba = np.clip(np.asarray(g.meshColor, float), 0, 1)
        lines.append(f'{indent}<geom {_a(name=g.name, type=t, size=_f(size), pos=_f(M.translation), quat=_f(_wxyz(M.rotation)), rgba=_f(rgba))}/>')
    return lines


def to_mjcf(robot: Robot, timestep: float = DEFAULT_TIMESTEP, integrator: str = "implicitfast",
            solref=DEFAULT_SOLREF, solimp=DEFAULT_SOLIMP, ctrl_limits: bool = True, visuals: bool = True,
            keyframe: bool = True) -> str:
    """MJCF text of the robot (see the module docstring for what is written and why)."""
    m = robot.model
    bnames = _body_names(robot)
    ch = _children(m)

    # sites: closure anchors per joint id, equality lines
    sites = {j: [] for j in range(m.njoints)}
    eqs = []
    for c in robot.closures:
        pairs = robot.anchor_pairs(c.spec)
        for k, (j1, M1, j2, M2, six) in enumerate(pairs):
            tag = c.spec.name if len(pairs) == 1 else f"{c.spec.name}_{'ab'[k]}"
            s1, s2 = f"{tag}_1", f"{tag}_2"
            sites[j1].append((s1, M1))
            sites[j2].append((s2, M2))
            eqs.append(f'    <{"weld" if six else "connect"} {_a(name=tag, site1=s1, site2=s2)}/>')
    for c in robot.couplings:  # joint equalities: MuJoCo's (y - y0) = P(x - x0) about qpos0 = our origin
        cs, P = c.spec, np.polynomial.Polynomial
        coef = (P(cs.polycoef)(P([-cs.origin[1], 1.0])) + cs.origin[0]).coef  # about q = 0, MuJoCo's qpos0 here
        coef = np.concatenate([coef, np.zeros(5)])[:5]
        eqs.append(f'    <joint {_a(name=cs.name, joint1=cs.joint, **({"joint2": cs.other} if cs.other else {}), polycoef=_f(coef))}/>')
    tf = m.frames[robot.task_frame_id]
    sites[tf.parentJoint].append(("task", tf.placement))
    # joint springs and dampers per velocity index: (stiffness, reference, damping)
    iq_s, iv_s, k_s, q0_s, d_s = robot.springs
    spring = {int(iv): (float(k), float(q0), float(d)) for iv, k, q0, d in zip(iv_s, k_s, q0_s, d_s)}
    friction = {int(iv): float(fc) for iv, fc in zip(*robot.dry_friction)}

    q_home = None
    if keyframe:
        try:
            q_home = closure.solve_closure(robot, robot.create_data(), robot.q_home)
        except Exception:  # a description without a closable home: no keyframe
            q_home = None

    def site_lines(j, indent):
        return [f'{indent}<site {_a(name=n, pos=_f(M.translation), quat=_f(_wxyz(M.rotation)), size="0.005", rgba="1 0.3 0.1 1")}/>'
                for n, M in sites[j]]

    def body(j, depth):
        ind = "  " * depth
        kind, axis = _joint_kind(m.joints[j])
        P = m.jointPlacements[j]
        if kind == "free" and q_home is not None:  # the free body's qpos0 = its home pose
            P = P * pin.XYZQUATToSE3(q_home[m.joints[j].idx_q:m.joints[j].idx_q + 7])
        lines = [f'{ind}<body {_a(name=bnames[j], pos=_f(P.translation), quat=_f(_wxyz(P.rotation)))}>']
        mass, lever, full = _inertial(m.inertias[j])
        lines.append(f'{ind}  <inertial {_a(pos=_f(lever), mass=repr(mass), fullinertia=_f(full))}/>')
        if kind == "free":
            lines.append(f'{ind}  <freejoint {_a(name=m.names[j])}/>')
        else:
            jtype = {"hinge": "hinge", "hinge_unbounded": "hinge", "slide": "slide", "ball": "ball"}[kind]
            attrs = dict(name=m.names[j], type=jtype)
            if jtype != "ball":
                attrs["axis"] = _f(axis)
            arm = m.armature[m.joints[j].idx_v]
            if arm > 0:  # <armature> of the description: in Pinocchio's mass matrix, so in MuJoCo's too
                attrs["armature"] = repr(float(arm))
            sp = [spring.get(m.joints[j].idx_v + k) for k in range(m.joints[j].nv)]
            if any(sp):  # <spring> and <dynamics damping> (a ball: one damping, MuJoCo's per joint)
                k, q0, d = next(x for x in sp if x)
                if k > 0:
                    attrs["stiffness"], attrs["springref"] = repr(k), repr(q0)
                if d > 0:
                    attrs["damping"] = repr(d)
            fc = [friction.get(m.joints[j].idx_v + k, 0.0) for k in range(m.joints[j].nv)]
            if max(fc, default=0.0) > 0:  # (a ball: one frictionloss, MuJoCo's per joint)
                attrs["frictionloss"] = repr(max(fc))
            lines.append(f'{ind}  <joint {_a(**attrs)}/>')
        if visuals:
            lines += _geoms(robot, j, ind + "  ")
        lines += site_lines(j, ind + "  ")
        for c in ch[j]:
            lines += body(c, depth + 1)
        lines.append(f"{ind}</body>")
        return lines

    out = [f"<mujoco {_a(model=robot.name)}>",
           f"  <!-- generated by parallel_dyn.mjcf from {Path(robot.urdf_path).name if robot.urdf_path else robot.description.source} -->",
           '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
           f'  <option {_a(timestep=repr(float(timestep)), gravity=_f(m.gravity.linear), integrator=integrator)}>',
           '    <flag contact="disable"/>',
           "  </option>",
           "  <default>",
           f'    <equality {_a(solref=_f(solref), solimp=_f(solimp))}/>',
           '    <geom contype="0" conaffinity="0"/>',
           "  </default>",
           "  <worldbody>"]
    if visuals:
        out += _geoms(robot, 0, "    ")
    out += site_lines(0, "    ")
    for c in ch[0]:
        out += body(c, 2)
    out.append("  </worldbody>")
    if eqs:
        out += ["  <equality>"] + eqs + ["  </equality>"]
    if robot.description.tendons:
        out.append("  <tendon>")
        for t in robot.description.tendons:
            out += [f"    <fixed {_a(name=t.name)}>"] + [f"      <joint {_a(joint=jn, coef=_f([c]))}/>"
                                                        for jn, c in t.joints] + ["    </fixed>"]
        out.append("  </tendon>")
    if robot.n_act:
        out.append("  <actuator>")
        tendons = {t.index: t for t in robot.description.tendons}
        for k, (jn, iv, n) in enumerate(zip(robot.actuated_joints, robot.idx_va, robot.reduction)):
            if k in tendons:  # over the fixed tendon written below
                out.append(f"    <motor {_a(name=f'{tendons[k].name}_motor', tendon=tendons[k].name, gear=_f([n]))}/>")
                continue
            attrs = dict(name=f"{jn}_motor", joint=jn, gear=_f([n]))
            lim = float(m.effortLimit[iv]) / abs(n)  # ctrl is the motor effort
            if ctrl_limits and np.isfinite(lim) and lim > 0:
                attrs["ctrlrange"] = _f([-lim, lim])
            out.append(f"    <motor {_a(**attrs)}/>")
        out.append("  </actuator>")
    if q_home is not None:
        out += ["  <keyframe>",
                f'    <key {_a(name="home", qpos=_f(qpos_from_pin(robot, q_home)))}/>',
                "  </keyframe>"]
    out.append("</mujoco>")
    return "\n".join(out) + "\n"


def export_mjcf(name_or_robot, path, **kwargs) -> Path:
    """Write the MJCF model of a robot (a name from `robots()` or a Robot) to `path`; returns the path."""
    robot = load(name_or_robot) if isinstance(name_or_robot, str) else name_or_robot
    path = Path(path)
    if path.parent and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(to_mjcf(robot, **kwargs))
    return path


def load_mujoco(robot: Robot, **kwargs):
    """(mujoco.MjModel, mujoco.MjData) of the exported robot (needs the `mujoco` package)."""
    import mujoco  # optional (a test extra), 0.3-0.5 s to import: only running the export needs it
    mj = mujoco.MjModel.from_xml_string(to_mjcf(robot, **kwargs))
    return mj, mujoco.MjData(mj)


# --- timing ------------------------------------------------------------------------------------------
def mujoco_step_us(robot, repeat: int = 200, steps: int = 100, **kwargs) -> float:
    """Median wall time [us] of one `mj_step` of the exported robot, from its home configuration at rest
    with the gravity-compensating actuator torques (so the state stays near home while timing).

    Each of `repeat` samples resets the state and times `steps` consecutive steps in one call
    (`mj_step(m, d, nstep)`: no Python overhead per step). robot: a Robot or a registered name."""
    return mujoco_stepper(robot, **kwargs)(repeat, steps, np.median)


def mujoco_stepper(robot, **kwargs):
    """`time(repeat, steps, reduce=min) -> us`: one `mj_step` of the exported robot [us], as
    `mujoco_step_us` measures it, the export built once (so that it can be timed in rounds interleaved
    with another plant's: a shared machine's slow spells then hit both)."""
    import mujoco  # optional (a test extra), 0.3-0.5 s to import: only running the export needs it

    robot = robot if isinstance(robot, Robot) else load(robot)
    rd = robot.create_data()
    q = closure.solve_closure(robot, rd, robot.q_home)
    try:  # holding it at rest; an underactuated robot (no inverse model) starts unforced
        tau = dynamics.inverse_dynamics(robot, rd, q, np.zeros(robot.nv), np.zeros(robot.nv)).tau_a
    except UnderactuatedError:
        tau = np.zeros(robot.n_act)
    mj, d = load_mujoco(robot, **kwargs)
    qpos = qpos_from_pin(robot, q, mj)

    def timed(repeat: int, steps: int, reduce=min) -> float:
        times = []
        for _ in range(repeat):
            mujoco.mj_resetData(mj, d)
            d.qpos[:], d.ctrl[:] = qpos, tau
            mujoco.mj_forward(mj, d)
            t0 = time.perf_counter()
            mujoco.mj_step(mj, d, steps)
            times.append(time.perf_counter() - t0)
        return 1e6 * float(reduce(times)) / steps

    return timed
