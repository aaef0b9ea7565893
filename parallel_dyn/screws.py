"""Screws: twists and wrenches in Plücker coordinates, reciprocity, and the screw systems of a mechanism.

Conventions (every function here):

* A screw is a 6-vector (a, b) written at one reference point O, the world origin unless a function
  says otherwise; a screw system is the span of the rows of a (k, 6) array.
* A **twist** is (ω, v): ω the angular velocity [rad/s], v the velocity [m/s] of the body point that
  coincides with O. A revolute joint of unit axis u through the point p has the unit twist (u, p × u),
  a prismatic joint along u the twist (0, u).
* A **wrench** is (f, m): f the force [N], m its moment about O [N m]. A unit force along u through p is
  (u, p × u), a unit couple about u is (0, u) — the same line coordinates as the twists.
* The **reciprocal product** of two screws is $1 ∘ $2 = a1 · b2 + a2 · b1; of a twist and a wrench it is
  the power f · v + m · ω [W], the same at every reference point (`shift`). A wrench is reciprocal to a
  twist when it does no work on it.
* Pinocchio orders motions the other way round, (v, ω); its forces (f, τ) are already in wrench order.
  `from_pinocchio` swaps a motion (a `pin.Motion`, a 6-vector, a Jacobian) and keeps a `pin.Force`.

Ranks use an SVD with a tolerance relative to the largest singular value (at least 1): the systems mix
metres and radians, so robots are expected in metre-sized units.

For a closed chain described as a tree plus loop closures (`parallel_dyn.robot.Robot`), the screw form
of the loop equations is `loop_matrix`: each closure's constraint wrenches (the reciprocal of the
closing joint's twists) against the tree joints' twists, built from the joint placements and axes
alone, so it is independent of Pinocchio's Jacobians, against which the tests check it. Its rank gives
the mobility and the redundant (over-constraint) rows; `platform_twist_system` the motion of a link.
For a parallel mechanism whose limbs are disjoint chains from the base to the platform, `robot_limbs`
gives each limb's twist system; `constraint_system` its constraint wrenches, and
`platform_twists` the reciprocal of their union, the platform's twist system.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import ParallelDynError

DEFAULT_TOL = 1e-9


class ScrewError(ParallelDynError, ValueError):
    """A screw computation asked of a mechanism it does not apply to (names the joint or closure)."""


# --- unit screws ------------------------------------------------------------------------------------------
def _unit(u, what="axis"):
    u = np.asarray(u, float).reshape(3)
    n = np.linalg.norm(u)
    if not (np.isfinite(n) and n > 0):
        raise ScrewError(f"{what} {u.tolist()} is not a finite non-zero direction")
    return u / n


def revolute(axis, point) -> np.ndarray:
    """Unit twist (u, p × u) of a rotation about `axis` through `point` (world frame, m)."""
    u = _unit(axis)
    return np.concatenate([u, np.cross(np.asarray(point, float), u)])


def prismatic(axis) -> np.ndarray:
    """Unit twist (0, u) of a translation along `axis`."""
    return np.concatenate([np.zeros(3), _unit(axis)])


def force(direction, point) -> np.ndarray:
    """Unit wrench (u, p × u) of a force along `direction` whose line passes through `point` [m]."""
    return revolute(direction, point)


def couple(direction) -> np.ndarray:
    """Unit wrench (0, u) of a pure couple about `direction`."""
    return prismatic(direction)


def shift(screws, point) -> np.ndarray:
    """The same screws written at the reference point `point` instead of O: b' = b - point × a
    (velocity of the body point at `point`, moment about `point`). Rows of a (k, 6) array or one 6-vector."""
    s = np.array(screws, float)
    s[..., 3:] -= np.cross(np.asarray(point, float), s[..., :3])
    return s


def from_pinocchio(motion_or_force) -> np.ndarray:
    """The screw of a Pinocchio motion or force: a `pin.Motion`, a 6-vector (v, ω) or a 6 x n Jacobian
    (returned as n rows of twists) in (ω, v) order; a `pin.Force` (f, τ) is already a wrench (f, m)."""
    if isinstance(motion_or_force, pin.Force):
        return motion_or_force.vector.copy()
    x = np.asarray(motion_or_force, float)  # a pin.Motion converts to its vector (v, ω)
    if x.ndim == 1:
        return np.concatenate([x[3:], x[:3]])
    return np.vstack([x[3:], x[:3]]).T


def reciprocal_product(s1, s2) -> np.ndarray | float:
    """a1 · b2 + a2 · b1 (broadcast over leading axes); for a twist and a wrench, the power [W]."""
    s1, s2 = np.asarray(s1, float), np.asarray(s2, float)
    return np.sum(s1[..., :3] * s2[..., 3:] + s1[..., 3:] * s2[..., :3], axis=-1)


# --- screw systems ----------------------------------------------------------------------------------------
def _rows(screws):
    s = np.asarray(screws, float)
    return s.reshape(-1, 6) if s.size else np.zeros((0, 6))


def _svd(S):
    S = _rows(S)
    if S.shape[0] == 0:
        return np.zeros(0), np.eye(6)
    _, sv, vt = np.linalg.svd(S)
    return sv, vt


def _cut(sv, tol):
    return int(np.sum(sv > tol * max(sv[0], 1.0))) if sv.size else 0


def rank(screws, tol=DEFAULT_TOL) -> int:
    """Order of the screw system spanned by the rows."""
    sv, _ = _svd(screws)
    return _cut(sv, tol)


def basis(screws, tol=DEFAULT_TOL) -> np.ndarray:
    """An orthonormal (Euclidean) basis (r, 6) of the span of the rows."""
    sv, vt = _svd(screws)
    return vt[:_cut(sv, tol)]


def reciprocal(screws, tol=DEFAULT_TOL) -> np.ndarray:
    """Basis (6 - r, 6) of the reciprocal system: every screw whose reciprocal product with each row is
    zero (the null space of S Δ with Δ = [[0, I], [I, 0]]). Of a limb's twists: its constraint wrenches;
    of a set of wrenches: the twists they allow."""
    S = _rows(screws)
    SD = np.hstack([S[:, 3:], S[:, :3]])  # S Δ: the product with x is S Δ x
    sv, vt = _svd(SD)
    return vt[_cut(sv, tol):]


def contains(system, screws, tol=1e-7) -> bool:
    """Whether every row of `screws` lies in the span of `system` (relative residual below tol)."""
    s = _rows(screws)
    B = basis(system)
    res = s - (s @ B.T) @ B if B.size else s
    return bool(np.all(np.linalg.norm(res, axis=1) <= tol * np.maximum(1.0, np.linalg.norm(s, axis=1))))


def same_system(a, b, tol=1e-7) -> bool:
    """Whether two sets of rows span the same screw system."""
    return rank(a) == rank(b) and contains(a, b, tol) and contains(b, a, tol)


def union(*systems) -> np.ndarray:
    """The rows of all systems stacked (their span is the sum of the systems)."""
    rows = [_rows(s) for s in systems]
    return np.vstack(rows) if rows else np.zeros((0, 6))


def motion_type(twists, tol=DEFAULT_TOL) -> tuple[int, int]:
    """(rotations, translations) of a twist system: the rank of its angular parts and the dimension of
    its pure translations (twists with ω = 0), e.g. (0, 3) for a Delta, (2, 2) for two rotations and two translations."""
    B = basis(twists, tol)
    n_rot = rank(np.hstack([B[:, :3], np.zeros((len(B), 3))]), tol) if len(B) else 0
    return n_rot, len(B) - n_rot


# --- serial chains from joint sequences ---------------------------------------------------------------------
@dataclass(frozen=True)
class ChainJoint:
    """One 1-DOF joint of a serial chain: kind 'R' or 'P', its axis in the frame of the link before it,
    and the offset [m] of its frame from that link's frame (in the link's frame)."""

    kind: str
    axis: tuple
    offset: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        if self.kind not in ("R", "P"):
            raise ScrewError(f"chain joint kind {self.kind!r} is not 'R' or 'P'")
        object.__setattr__(self, "_u", _unit(self.axis, "chain joint axis"))
        object.__setattr__(self, "_d", np.asarray(self.offset, float))


def chain_twists(joints, q, base_rotation=None, base_position=None):
    """World twists (n, 6) of a serial chain's joints at positions q [rad or m], and the placement
    (rotation (3, 3), position (3,)) of its last link. The chain starts at the base frame (default:
    world), each joint frame sits at the previous link's frame plus its offset."""
    R = np.eye(3) if base_rotation is None else np.array(base_rotation, float)
    p = np.zeros(3) if base_position is None else np.array(base_position, float)
    out = np.zeros((len(joints), 6))
    for k, (j, qk) in enumerate(zip(joints, np.asarray(q, float))):
        if j._d.any():
            p = p + R @ j._d
        u = R @ j._u
        if j.kind == "R":
            out[k, :3] = u
            out[k, 3:] = np.cross(p, u)
            if qk:
                R = R @ pin.exp3(j._u * qk)
        else:
            out[k, 3:] = u
            p = p + u * qk
    return out, (R, p)


# --- limbs and mobility ------------------------------------------------------------------------------------
@dataclass
class Limb:
    """A serial limb between the base and the platform: the world twists of its joint freedoms (rows)."""

    name: str
    twists: np.ndarray
    joints: tuple = ()

    @property
    def n(self) -> int:
        return len(self.twists)


def constraint_system(limb_or_twists, tol=DEFAULT_TOL) -> np.ndarray:
    """A limb's constraint wrenches: the reciprocal of its twist system (basis rows)."""
    t = limb_or_twists.twists if isinstance(limb_or_twists, Limb) else limb_or_twists
    return reciprocal(t, tol)


def platform_twists(limbs, tol=DEFAULT_TOL) -> np.ndarray:
    """The platform's twist system: the reciprocal of the union of the limbs' constraint wrenches."""
    return reciprocal(union(*[constraint_system(lb, tol) for lb in limbs]), tol)


@dataclass(frozen=True)
class Mobility:
    """Screw count of a mechanism at one configuration.

    platform_dof: order of the platform's twist system; idle: limb freedoms that do not move the
    platform (a leg spinning about its axis); mobility = platform_dof + idle; constraints: limb
    constraint wrenches in all; independent: order of their union (6 - platform_dof); redundant =
    constraints - independent (over-constraint); rotations / translations: `motion_type` of the
    platform."""

    platform_dof: int
    idle: int
    mobility: int
    constraints: int
    independent: int
    redundant: int
    rotations: int
    translations: int


def limb_mobility(limbs, tol=DEFAULT_TOL) -> Mobility:
    """The screw count of a parallel mechanism from its limbs (disjoint chains base -> platform)."""
    C = [constraint_system(lb, tol) for lb in limbs]
    Tp = reciprocal(union(*C), tol)
    idle = sum(lb.n - rank(lb.twists, tol) for lb in limbs)
    n_c = sum(len(c) for c in C)
    indep = rank(union(*C), tol) if n_c else 0
    rot, tr = motion_type(Tp, tol)
    return Mobility(len(Tp), idle, len(Tp) + idle, n_c, indep, n_c - indep, rot, tr)


# --- screws of a robot description ----------------------------------------------------------------------------
_AXES = {"X": 0, "Y": 1, "Z": 2}


def _local_joint_twists(jm):
    """Motion subspace of one joint in its own frame, as twists (n_v, 6) at the joint frame's origin,
    read from the joint type and its axis (not from Pinocchio's motion-subspace matrices)."""
    name = jm.shortname()
    e = np.eye(3)
    kind = name.removeprefix("JointModel")
    if kind in ("RX", "RY", "RZ", "RUBX", "RUBY", "RUBZ"):
        return np.concatenate([e[_AXES[kind[-1]]], np.zeros(3)])[None]
    if kind == "RevoluteUnaligned":
        return np.concatenate([_unit(jm.extract().axis), np.zeros(3)])[None]
    if kind == "RevoluteUnboundedUnaligned":  # (a URDF continuous joint) its binding has no axis: the
        jd = jm.createData()                  # rotation by 1 rad about it is exp3(axis)
        jm.calc(jd, np.array([np.cos(1.0), np.sin(1.0)]))
        return np.concatenate([_unit(pin.log3(jd.M.rotation)), np.zeros(3)])[None]
    if kind in ("PX", "PY", "PZ"):
        return np.concatenate([np.zeros(3), e[_AXES[kind[-1]]]])[None]
    if kind == "PrismaticUnaligned":
        return np.concatenate([np.zeros(3), _unit(jm.extract().axis)])[None]
    if kind == "Spherical":  # velocity = the angular velocity in the child frame
        return np.hstack([e, np.zeros((3, 3))])
    if kind == "FreeFlyer":  # velocity = (linear, angular) of the child frame, in the child frame
        return np.vstack([np.hstack([np.zeros((3, 3)), e]), np.hstack([e, np.zeros((3, 3))])])
    raise ScrewError(f"joint type {name} has no screw description here (revolute, prismatic, spherical, "
                     f"free flyer)")


def _placed(M, local):
    """Twists given at the origin of frame M (in M's axes) -> world twists at the world origin."""
    R, p = M.rotation, M.translation
    a, b = local[:, :3] @ R.T, local[:, 3:] @ R.T
    return np.hstack([a, b + np.cross(p, a)])


def joint_twists(robot, rd, q) -> np.ndarray:
    """World twists (nv, 6) of every tree freedom at q, in velocity-index order: row i is the twist of
    the child body relative to the parent for a unit velocity v_i (from the joint placements and axes).
    A mimic joint (no velocity of its own, moving its child with its primary's) is refused."""
    m, d = robot.model, rd.data
    pin.forwardKinematics(m, d, np.asarray(q, float))
    T = np.zeros((m.nv, 6))
    for j in range(1, m.njoints):
        jm = m.joints[j]
        try:
            local = _local_joint_twists(jm)
        except ScrewError as e:
            raise ScrewError(f"{robot.name}: joint {m.names[j]!r}: {e}") from None
        T[jm.idx_v:jm.idx_v + jm.nv] = _placed(d.oMi[j], local)
    return T


def _support_v(model, jid) -> np.ndarray:
    """Velocity indices of the joints on the tree path from the world to joint jid."""
    idx = []
    for j in model.supports[jid]:
        if j == 0:
            continue
        jm = model.joints[j]
        idx.extend(range(jm.idx_v, jm.idx_v + jm.nv))
    return np.array(idx, int)


def _closure_anchors(robot, rd, spec):
    """(joint 1, world placement of anchor 1, joint 2) of a closure, at the placements in rd.data."""
    j1, M1, j2, _, _ = robot.anchor_pairs(spec)[0]
    return j1, (rd.data.oMi[j1] if j1 else pin.SE3.Identity()) * M1, j2


def closure_wrenches(robot, rd, closure) -> np.ndarray:
    """Constraint wrenches (k, 6) of one loop closure at the placements in rd.data (after
    `joint_twists`): the reciprocal of the closing joint's twists — three forces through the point of a
    spherical closure; three forces and three couples of a weld; three forces and the two couples normal
    to the axis of a revolute closure."""
    spec = closure.spec if hasattr(closure, "spec") else closure
    _, M, _ = _closure_anchors(robot, rd, spec)
    p, R = M.translation, M.rotation
    forces = np.array([force(R[:, k], p) for k in range(3)])
    if spec.type == "spherical":
        return forces
    if spec.type == "weld":
        return np.vstack([forces, [couple(R[:, k]) for k in range(3)]])
    if spec.type == "revolute":
        return np.vstack([forces, [couple(R[:, k]) for k in range(2)]])  # free about link1's z axis
    raise ScrewError(f"{robot.name}: closure {spec.name!r}: type {spec.type!r} has no screw description")


def loop_matrix(robot, rd, q) -> np.ndarray:
    """The screw form of the loop equations, A (n_wrenches, nv): A[k, i] is the reciprocal product of
    closure wrench k with tree freedom i, signed (+ on link2's path, - on link1's, 0 on both). A v = 0
    is J_c v = 0 written with screws; rank(A) = rank(J_c)."""
    m = robot.model
    T = joint_twists(robot, rd, q)
    rows = []
    for c in robot.closures:
        j1, _, j2 = _closure_anchors(robot, rd, c.spec)
        sign = np.zeros(m.nv)
        sign[_support_v(m, j2)] += 1.0
        sign[_support_v(m, j1)] -= 1.0
        W = closure_wrenches(robot, rd, c)
        rows.append(reciprocal_product(W[:, None, :], T[None, :, :]) * sign)
    return np.vstack(rows) if rows else np.zeros((0, m.nv))


@dataclass(frozen=True)
class ClosureCount:
    """Mobility of a tree-plus-closures description from its loop matrix: nv tree freedoms, `rows`
    closure wrenches of which `rank` independent; mobility = nv - rank; redundant = rows - rank."""

    nv: int
    rows: int
    rank: int
    mobility: int
    redundant: int


def closure_mobility(robot, rd, q, tol=DEFAULT_TOL) -> ClosureCount:
    """Mobility and over-constraint of a robot at q from the screw loop matrix."""
    A = loop_matrix(robot, rd, q)
    r = rank_matrix(A, tol)
    return ClosureCount(robot.nv, len(A), r, robot.nv - r, len(A) - r)


def rank_matrix(A, tol=DEFAULT_TOL) -> int:
    """Rank of any matrix with the relative SVD tolerance used for screw systems."""
    if A.size == 0:
        return 0
    sv = np.linalg.svd(A, compute_uv=False)
    return _cut(sv, tol)


def platform_twist_system(robot, rd, q, link=None, tol=DEFAULT_TOL) -> np.ndarray:
    """Basis (r, 6) of the twists of `link` (default: the task link) that keep every loop closed:
    the link's twist Σ $_i v_i over its tree path for every v in the null space of `loop_matrix`."""
    m = robot.model
    A = loop_matrix(robot, rd, q)
    T = joint_twists(robot, rd, q)  # same placements as A
    jid = m.frames[robot.frame_id(link or robot.task.link)].parentJoint
    sel = np.zeros(m.nv)
    sel[_support_v(m, jid)] = 1.0
    if A.shape[0]:
        _, sv, vt = np.linalg.svd(A)
        N = vt[_cut(sv, tol):].T
    else:
        N = np.eye(m.nv)
    return basis(((T * sel[:, None]).T @ N).T, tol)


def robot_limbs(robot, rd, q, link=None) -> list[Limb]:
    """The limbs of a parallel robot at q, for `limb_mobility`: the platform's own tree path (unless it is
    a free joint on the world), and for every closure on the platform the other side's tree path plus
    the closing joint's freedoms (three rotations of a spherical closure, one of a revolute, none of a
    weld). Raises ScrewError when the structure is not limbs in parallel: a closure away from the
    platform (a parallelogram inside a limb) or two limbs sharing a joint."""
    m = robot.model
    T = joint_twists(robot, rd, q)
    link = link or robot.task.link
    pj = m.frames[robot.frame_id(link)].parentJoint
    platform_path = _support_v(m, pj)
    limbs, used = [], {}
    root = m.supports[pj][1] if len(m.supports[pj]) > 1 else 0
    if root and not (m.joints[root].shortname() == "JointModelFreeFlyer" and len(m.supports[pj]) == 2):
        limbs.append(Limb(f"tree path to {link}", T[platform_path], tuple(m.names[j] for j in m.supports[pj][1:])))
        used.update({i: limbs[-1].name for i in platform_path})
    elif root:
        platform_path = np.zeros(0, int)  # the platform floats: its free joint belongs to no limb
    for c in robot.closures:
        spec = c.spec
        j1, M1, j2 = _closure_anchors(robot, rd, spec)
        if pj not in (j1, j2):
            raise ScrewError(f"{robot.name}: closure {spec.name!r} does not attach to the platform {link!r}: "
                             f"not limbs in parallel (use closure_mobility)")
        other = j2 if j1 == pj else j1
        path = list(_support_v(m, other))
        for i in path:
            if i in set(platform_path):
                raise ScrewError(f"{robot.name}: closure {spec.name!r} branches off the platform's own chain: "
                                 f"not disjoint limbs (use closure_mobility)")
            if i in used:
                raise ScrewError(f"{robot.name}: closure {spec.name!r} and {used[i]!r} share a joint: "
                                 f"not disjoint limbs (use closure_mobility)")
            used[i] = spec.name
        R, p = M1.rotation, M1.translation
        closing = {"spherical": [revolute(R[:, k], p) for k in range(3)], "weld": [],
                   "revolute": [revolute(R[:, 2], p)]}[spec.type]
        twists = np.vstack([T[path]] + ([np.array(closing)] if closing else []))
        limbs.append(Limb(spec.name, twists, tuple(m.names[j] for j in m.supports[other][1:]) +
                          ((f"{spec.name} ({spec.type})",) if closing else ())))
    return limbs
