"""Kinematic calibration of U-P-S platforms (the legs' joint centres and length offsets) from the legs'
encoder readings and the platform pose measured externally (laser tracker, camera).

Frames and units: the base frame is the robot's world frame; the platform frame is its task frame (the
frame whose pose is measured; `<task coordinates="x y z roll pitch yaw">` on the platform). A pose is
(x, y, z) [m] and roll, pitch, yaw [rad] with R = Rz(yaw) Ry(pitch) Rx(roll), the toolkit's task
coordinates (kinematics.py; pinocchio.rpy). Leg i (in the order of the robot's actuators) joins its U-joint
centre a_i (base frame) to its S-joint centre d_i (platform frame):

    || p + R d_i - a_i || = l_i + s_i + o_i

with l_i the reading (the leg's actuated prismatic coordinate [m], as `simulate` logs qa), s_i the model's
fixed distance from that coordinate's zero to the S centre (0 when the rod's S point is the joint's origin)
and o_i the leg offset estimated here: true coordinate = reading + o_i (a reading is short by o_i).

The 7 parameters of a leg (a_i, d_i, o_i; 42 for six legs) are estimated by nonlinear least squares on
this inverse-kinematic residual (scipy least_squares, analytic Jacobian) from the nominal geometry read off
the model (the U-P-S layout reader of the compiled plant, simulation/plants/ups.py). The equations are
weighted by the covariance the pose noise induces on them (Gauss-Markov: C = J_l diag(sp^2 I, so^2 I) J_l^T
+ sl^2 I per pose, J_l the legs' inverse Jacobian): the orientation noise is shared by the six legs of a
pose, and weighting by it divides the worst parameter's standard deviation by four on a shipped robot.

    legs = ups_legs(robot)                          # nominal geometry, what a calibrated file changes
    meas = read_measurements("M.csv", legs)         # columns l1..ln, x, y, z, roll, pitch, yaw
    cal = calibrate(legs, meas)                     # Calibration: geometry, sigma, observability, RMS
    write_calibrated(legs, cal.geometry, "calibrated.urdf")
    p = plan(legs, 50)                              # 50 poses chosen by observability in the workspace box
    truth = true_geometry(legs.nominal, 1.5e-3)     # synthetic checks: a perturbed robot and its readings
    meas = synthesize(truth, p.poses)

Observability: with poses in the base frame every parameter is identifiable once the poses spread (no
gauge freedom); a pose set that does not fix some is refused, naming them (`Observability.unidentifiable`).
Poses in a tracker's own frame must be brought into the base frame first: the a_i would come out in the
tracker's frame, and estimating the tracker's placement too would be a 6-DOF gauge freedom with the a_i.
Poses are chosen by Borm and Menq's O1 = (s_1 ... s_n)^(1/n) / sqrt(m) of the unweighted Jacobian
(residual and parameters both in mm; maximising it is D-optimal design), greedily and then by exchanges,
from the corners of the robot's registered workspace box and random poses in it.
"""
from __future__ import annotations

import csv
import functools
import itertools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from lxml import etree

from .. import closure, kinematics, legs as L
from ..errors import InputError, ParallelDynError
from ..robot import Robot, robot_from_text
from ..simulation.plants import ups
from .pipeline import one_blas_thread
from .robot_file import save_tree

POSE = ("x", "y", "z", "roll", "pitch", "yaw")
MIN_POSES = 8  # 7 parameters per leg, one equation per leg and pose; one more estimates the noise
MAX_MISMATCH = 0.02  # [m] a pose this far from its readings on the nominal geometry is no calibration datum
UNIDENTIFIED_SIGMA = 1e-3  # [m] a parameter direction the data fix no better than this is not identified
# Candidate poses stay where the legs' inverse Jacobian [m/m, m/rad] is conditioned within this factor of the
# box centre's: the corners of a box approach type-II singularities (40 x the centre's on a shipped robot),
# where the robot is weak and a mm of geometry moves the pose by degrees; at 10 x, 1.5 mm errors left the
# nominal geometry without a forward solution at one planned pose in two sets, at 5 x at none (in ten)
CONDITION_SPREAD = 5.0
# The registered workspace box is a tracking test's; a calibration wants the legs' directions as varied as
# the robot reaches: on the registered 6-UPS benchmark, 50 poses in the box widened twice (then filtered as above)
# bring the largest parameter sigma from 0.068 to 0.015 mm at 0.01 mm / 0.005 deg pose noise.
SPREAD = 2.0
# A planned pose keeps this far from the stroke ends [m]: the real robot is millimetres off the nominal one,
# and a pose planned at a stroke end may be out of its reach.
STROKE_MARGIN = 5e-3
MM = 1e-3


@dataclass(frozen=True)
class Noise:
    """Measurement noise (one standard deviation): position per axis [m], orientation per axis (a small
    rotation, base frame) [rad], leg readings [m] (a quantum q reads as q / sqrt(12))."""

    position: float = 1e-5
    orientation: float = float(np.radians(0.005))
    leg: float = 0.0

    def check(self):
        vals = (self.position, self.orientation, self.leg)
        if not all(np.isfinite(v) and v >= 0 for v in vals) or not (self.position > 0 and self.orientation > 0):
            raise InputError(f"measurement noise: position and orientation must be > 0 and the leg noise >= 0 "
                             f"(they weight the equations), got {vals}")
        return self


@dataclass
class Geometry:
    """A U-P-S platform's calibrated geometry, legs in actuator order: a (n, 3) U centres, base frame [m];
    d (n, 3) S centres, platform (task) frame [m]; offset (n,) [m]: true coordinate = reading + offset;
    s (n,) the model's fixed S distance beyond the coordinate [m] (not estimated)."""

    a: np.ndarray
    d: np.ndarray
    offset: np.ndarray
    s: np.ndarray

    @property
    def n(self) -> int:
        return len(self.a)

    def vector(self) -> np.ndarray:
        """The 7n parameters (a.ravel(), d.ravel(), offset) [m]."""
        return np.concatenate([self.a.ravel(), self.d.ravel(), self.offset])

    def with_vector(self, theta) -> "Geometry":
        n = self.n
        theta = np.asarray(theta, float)
        return Geometry(theta[:3 * n].reshape(n, 3), theta[3 * n:6 * n].reshape(n, 3), theta[6 * n:].copy(),
                        self.s.copy())

    def lengths(self, poses) -> np.ndarray:
        """Distances a_i -> S centre (m, n) [m] at poses (m, 6)."""
        return np.array([L.leg_lengths(self.a, self.d, x[:3], rotation(x)) for x in np.atleast_2d(poses)])

    def readings(self, poses) -> np.ndarray:
        """The leg readings (m, n) [m] that put the platform at poses (m, 6): the calibrated robot's IK."""
        return self.lengths(poses) - self.s - self.offset


def parameter_names(n: int) -> list[str]:
    """Names of the 7n parameters, in Geometry.vector order: a1.x .. an.z, d1.x .. dn.z, offset1 .. offsetn."""
    return ([f"a{i}.{c}" for i in range(1, n + 1) for c in "xyz"] + [f"d{i}.{c}" for i in range(1, n + 1) for c in "xyz"]
            + [f"offset{i}" for i in range(1, n + 1)])


def rotation(pose) -> np.ndarray:
    """R of a pose (x, y, z, roll, pitch, yaw): the toolkit's task-coordinate convention."""
    return pin.rpy.rpyToMatrix(*np.asarray(pose, float)[3:6])


# --- the model's legs --------------------------------------------------------------------------------------
@dataclass
class UpsLegs:
    """What calibration reads off a U-P-S robot, legs in actuator order: the nominal Geometry, and per leg
    the URDF elements a calibrated file changes (the U joint whose origin is a_i, the S closure and which
    of its ends is on the leg), the prismatic axis and S point in the leg joint's frame, the coordinate's
    limits [m]; the task frame's placement on the platform joint."""

    robot: Robot
    nominal: Geometry
    u_joints: list
    closures: list
    leg_end: list  # "link1" or "link2": the closure's end on the leg
    axes: np.ndarray  # (n, 3) prismatic axes, leg joint frame
    tips: np.ndarray  # (n, 3) S points, leg joint frame
    limits: np.ndarray  # (n, 2)
    task_placement: pin.SE3
    leg_joints: list = field(default_factory=list)

    @property
    def n(self) -> int:
        return self.nominal.n


def ups_legs(robot: Robot) -> UpsLegs:
    """The legs of a U-P-S robot (a platform on a free flyer, legs of two revolutes through one point and a
    prismatic joint, closed by a spherical closure on the platform). InputError names the robot and what
    does not fit: another structure, a task frame off the platform or not a 6-D pose, an unactuated leg."""
    rd = robot.create_data()
    layout = ups.fits(robot, closure.solve_closure(robot, rd, robot.q_home))
    m = robot.model

    def refuse(why):
        raise InputError(f"{robot.name}: cannot calibrate: {why}")

    task = m.frames[robot.task_frame_id]
    if task.parentJoint != layout.ff_joint:
        refuse(f"the task frame {task.name!r} is not on the platform (it moves with joint {m.names[task.parentJoint]!r})")
    if tuple(robot.task_frames[0][1]) != POSE:
        refuse(f"its task coordinates {list(robot.task_frames[0][1])} are not the platform pose {list(POSE)}")
    found = {}  # actuator index -> the leg's numbers
    for k, (cm, j1) in enumerate(zip(robot.rigid_constraint_models, layout.leg_joint)):
        j3 = j1 + 2  # the layout's leg: revolute j1, revolute j1 + 1, prismatic j1 + 2
        geo = np.array(layout.leg_geo[40 * k:40 * k + 40])
        iq = m.joints[j3].idx_q
        if iq not in robot.idx_qa:
            refuse(f"the leg joint {m.names[j3]!r} is not actuated: its length is not measured")
        end = "link1" if cm.joint1_id == j3 else "link2"
        tip = cm.joint1_placement if end == "link1" else cm.joint2_placement
        found[list(robot.idx_qa).index(iq)] = {
            "a": geo[:3], "d": task.placement.actInv(np.array(layout.leg_anchor[3 * k:3 * k + 3])), "s": geo[39],
            "u_joint": m.names[j1], "closure": cm.name, "end": end, "axis": geo[36:39], "tip": np.array(tip.translation),
            "limits": (m.lowerPositionLimit[iq], m.upperPositionLimit[iq]), "joint": m.names[j3]}
    if len(found) != robot.n_act:
        refuse(f"{robot.n_act} actuators but {len(found)} legs")

    def col(key):
        return [found[i][key] for i in sorted(found)]
    nominal = Geometry(np.array(col("a")), np.array(col("d")), np.zeros(len(found)), np.array(col("s"), float))
    return UpsLegs(robot, nominal, col("u_joint"), col("closure"), col("end"), np.array(col("axis")),
                   np.array(col("tip")), np.array(col("limits"), float), task.placement, col("joint"))


def as_legs(robot) -> UpsLegs:
    return robot if isinstance(robot, UpsLegs) else ups_legs(robot)


def _one_blas_thread(f):
    """`f` with BLAS on one thread: a 300 x 42 SVD takes 1 ms so, 0.8 s on two threads of a shared machine."""
    @functools.wraps(f)
    def wrapped(*args, **kwargs):
        with one_blas_thread():
            return f(*args, **kwargs)
    return wrapped


# --- measurements ------------------------------------------------------------------------------------------
@dataclass
class Measurements:
    """Leg readings (m, n) [m] and measured platform poses (m, 6) [m, rad]; `source` names them in errors."""

    legs: np.ndarray
    poses: np.ndarray
    source: str = "measurements"

    def __len__(self):
        return len(self.poses)


def read_measurements(path, legs: UpsLegs | int, min_poses: int = MIN_POSES) -> Measurements:
    """Measurements from a CSV with a header l1..ln, x, y, z, roll, pitch, yaw (other columns ignored);
    InputError names the file, line and column of a missing column or a value that is not a finite number,
    or the file with fewer than min_poses rows."""
    path = Path(path)
    n = legs if isinstance(legs, int) else legs.n
    cols = [f"l{i}" for i in range(1, n + 1)] + list(POSE)
    if not path.is_file():
        raise InputError(f"{path}: no such measurement file")
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        header = [h.strip() for h in reader.fieldnames or []]
        missing = [c for c in cols if c not in header]
        if missing:
            raise InputError(f"{path}: missing column(s) {', '.join(missing)} (a measurement file has "
                             f"{', '.join(cols)}; metres and radians)")
        rows = []
        for k, row in enumerate(reader):
            row = {(h or "").strip(): v for h, v in row.items()}
            vals = []
            for c in cols:
                text = (row.get(c) or "").strip()
                try:
                    v = float(text)
                except ValueError:
                    v = np.nan
                if not np.isfinite(v):
                    raise InputError(f"{path}, line {k + 2}, column {c}: {text!r} is not a finite number")
                vals.append(v)
            rows.append(vals)
    if len(rows) < min_poses:
        raise InputError(f"{path}: {len(rows)} poses; calibration needs at least {min_poses} (7 parameters per "
                         f"leg, each pose gives one equation per leg), and many more to be accurate (50)")
    X = np.array(rows)
    return Measurements(X[:, :n], X[:, n:], str(path))


def write_poses(path, poses, readings=None) -> Path:
    """A CSV of poses (columns x..yaw [m, rad]), with the leg readings l1..ln [m] first when given (a
    measurement file, or a plan: the readings that drive the nominal robot to each pose)."""
    poses = np.atleast_2d(poses)
    head = ([f"l{i}" for i in range(1, readings.shape[1] + 1)] if readings is not None else []) + list(POSE)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(head)
        for k, x in enumerate(poses):
            w.writerow([repr(float(v)) for v in ([*readings[k]] if readings is not None else []) + [*x]])
    return path


def check_measurements(legs: UpsLegs, meas: Measurements, max_mismatch: float = MAX_MISMATCH):
    """InputError naming the line and leg of a reading outside the leg's stroke (an unreachable pose), or
    of a pose more than max_mismatch [m] from where the readings put it on the nominal geometry (a pose in
    another frame, in mm or in degrees)."""
    if meas.legs.shape[1] != legs.n or meas.poses.shape[1] != 6 or len(meas.legs) != len(meas.poses):
        raise InputError(f"{meas.source}: expected {legs.n} readings and 6 pose coordinates per row")
    for k, (l, x) in enumerate(zip(meas.legs, meas.poses)):
        lo, hi = legs.limits[:, 0], legs.limits[:, 1]
        out = np.flatnonzero((l < lo - 1e-9) | (l > hi + 1e-9))
        if out.size:
            i = out[0]
            raise InputError(f"{meas.source}, line {k + 2}, column l{i + 1}: the reading {l[i]:.6g} m of leg {i + 1} "
                             f"({legs.leg_joints[i]}) is outside its stroke [{lo[i]:.6g}, {hi[i]:.6g}] m: unreachable")
        e = legs.nominal.readings(x)[0] - l
        i = int(np.argmax(np.abs(e)))
        if abs(e[i]) > max_mismatch:
            raise InputError(f"{meas.source}, line {k + 2}: the pose needs leg {i + 1} {e[i] / MM:+.1f} mm from its "
                             f"reading on the nominal geometry (more than {max_mismatch / MM:g} mm: a pose in "
                             f"another frame, in mm or in degrees?)")


# --- the identification equations --------------------------------------------------------------------------
def _unit_legs(geometry: Geometry, poses):
    """(u (m, n, 3) unit leg vectors, R (m, 3, 3), lengths (m, n)) at poses, base frame."""
    R = np.array([rotation(x) for x in poses])
    v = poses[:, None, :3] + np.einsum("jkl,il->jik", R, geometry.d) - geometry.a[None]
    n = np.linalg.norm(v, axis=2)
    return v / n[..., None], R, n


def leg_rows(geometry: Geometry, poses) -> np.ndarray:
    """(m, n, 7): each leg's row of the residual's Jacobian at each pose, over its own (a_i, d_i, o_i)
    (the residual of leg i depends on leg i's parameters only) [m/m]."""
    u, R, _ = _unit_legs(geometry, np.atleast_2d(poses))
    ur = np.einsum("jik,jkl->jil", u, R)  # d|l|/d d_i = u^T R: d_i is in the platform frame
    return np.concatenate([-u, ur, -np.ones(u.shape[:2] + (1,))], axis=2)


def ik_residual(geometry: Geometry, meas: Measurements) -> tuple[np.ndarray, np.ndarray]:
    """(r (m n,), J (m n, 7n)): r = |p + R d_i - a_i| - (l_i + s_i + o_i) [m] pose by pose, leg by leg, and
    its Jacobian over Geometry.vector() [m/m]."""
    _, _, lengths = _unit_legs(geometry, meas.poses)
    r = lengths - (meas.legs + geometry.s + geometry.offset)
    return r.ravel(), _full(leg_rows(geometry, meas.poses))


def _full(rows) -> np.ndarray:
    """The (m n, 7n) Jacobian of per-leg rows (m, n, 7), columns in Geometry.vector order."""
    m, n, _ = rows.shape
    J = np.zeros((m, n, 7 * n))
    i = np.arange(n)
    for c in range(3):
        J[:, i, 3 * i + c] = rows[:, :, c]
        J[:, i, 3 * n + 3 * i + c] = rows[:, :, 3 + c]
    J[:, i, 6 * n + i] = rows[:, :, 6]
    return J.reshape(m * n, 7 * n)


def _whitening(geometry: Geometry, poses, noise: Noise) -> np.ndarray:
    """(m, n, n) W with W C W^T = I, C the covariance the pose and leg noise give a pose's n residuals."""
    S = np.diag([noise.position ** 2] * 3 + [noise.orientation ** 2] * 3)
    W = []
    for x in poses:
        J = L.inverse_jacobian(geometry.a, geometry.d, x[:3], rotation(x))  # residual change per [v; omega]
        C = J @ S @ J.T + noise.leg ** 2 * np.eye(len(J))
        W.append(np.linalg.inv(np.linalg.cholesky(C)))
    return np.array(W)


# --- observability -----------------------------------------------------------------------------------------
@dataclass
class Observability:
    """Of a pose set: singular values and condition number of the identification Jacobian (residual and
    parameters in mm, columns normalised to unit length), O1 = (s_1 ... s_n)^(1/n) / sqrt(m) (Borm and
    Menq; unnormalised), each parameter's predicted standard deviation [m] under the declared noise, and
    the parameters not identified: those whose unit vector has a squared projection above 0.1 on the span
    of the directions the weighted data fix no better than UNIDENTIFIED_SIGMA."""

    singular_values: np.ndarray
    condition: float
    index: float
    sigma: np.ndarray
    unidentifiable: list

    def summary(self) -> dict:
        return {"singular_values": self.singular_values.tolist(), "condition": self.condition,
                "observability_index": self.index, "unidentifiable": list(self.unidentifiable)}


def o1(rows) -> float:
    """Borm and Menq's O1 of per-leg rows (m, n, 7): the Jacobian is block diagonal by leg."""
    s = np.concatenate([np.linalg.svd(rows[:, i], compute_uv=False) for i in range(rows.shape[1])])
    return float(np.exp(np.mean(np.log(np.maximum(s, 1e-300)))) / np.sqrt(rows.shape[0] * rows.shape[1]))


@_one_blas_thread
def observability(legs, poses, noise: Noise = Noise(), geometry: Geometry | None = None) -> Observability:
    """The Observability of poses (m, 6) on `geometry` (default: the nominal one)."""
    legs = as_legs(legs)
    g = legs.nominal if geometry is None else geometry
    poses = np.atleast_2d(np.asarray(poses, float))
    rows = leg_rows(g, poses)
    J = _full(rows)
    norms = np.linalg.norm(J, axis=0)
    s = np.linalg.svd(J / np.where(norms > 0, norms, 1.0), compute_uv=False)
    W = _whitening(g, poses, noise.check())
    Jw = np.einsum("jab,jbk->jak", W, J.reshape(len(poses), legs.n, -1)).reshape(J.shape)
    _, sw, vt = np.linalg.svd(Jw, full_matrices=True)
    sw = np.concatenate([sw, np.zeros(vt.shape[0] - len(sw))])
    weak = sw * UNIDENTIFIED_SIGMA < 1.0  # the std along that direction exceeds UNIDENTIFIED_SIGMA
    share = (vt[weak] ** 2).sum(axis=0)
    names = parameter_names(legs.n)
    bad = [names[k] for k in np.flatnonzero(share > 0.1)]
    sigma = np.sqrt(((vt.T / np.maximum(sw, 1e-12 * sw[0])) ** 2).sum(axis=1))  # a null direction: huge, finite
    return Observability(s, float(s[0] / s[-1]) if s[-1] > 0 else float("inf"), o1(rows), sigma, bad)


# --- calibration -------------------------------------------------------------------------------------------
def forward(geometry: Geometry, readings, start, tol=1e-13, max_iter=30) -> np.ndarray:
    """Poses (m, 6) that the readings (m, n) [m] give on `geometry`, by Newton from the poses `start`
    (the measured ones: the branch nearby), its step halved until the residual falls; where the readings
    have no pose near `start` on this geometry (beyond one of its singularities) the pose where their
    residual is least."""
    out = []
    for l, x in zip(np.atleast_2d(readings), np.atleast_2d(start)):
        p, R = np.array(x[:3], float), rotation(x)
        target = l + geometry.s + geometry.offset
        e = target - L.leg_lengths(geometry.a, geometry.d, p, R)
        for _ in range(max_iter):
            if np.abs(e).max() < tol:
                break
            dx = np.linalg.solve(L.inverse_jacobian(geometry.a, geometry.d, p, R), e)
            for _ in range(20):  # halve a step that overshoots (far from the solution, near a singularity)
                p1, R1 = p + dx[:3], pin.exp3(dx[3:]) @ R
                e1 = target - L.leg_lengths(geometry.a, geometry.d, p1, R1)
                if np.linalg.norm(e1) < np.linalg.norm(e) or np.abs(e1).max() < tol:
                    break
                dx = dx / 2
            p, R, e = p1, R1, e1
        out.append(np.concatenate([p, pin.rpy.matrixToRpy(R)]))
    return np.array(out)


def pose_errors(geometry: Geometry, meas: Measurements) -> tuple[float, float]:
    """(position RMS [m], orientation RMS [rad]) over the poses of the pose the readings give on geometry
    against the measured pose (position: the norm of the 3-D error; orientation: the rotation angle)."""
    X = forward(geometry, meas.legs, meas.poses)
    dp = np.linalg.norm(X[:, :3] - meas.poses[:, :3], axis=1)
    dth = [np.linalg.norm(pin.log3(rotation(x) @ rotation(y).T)) for x, y in zip(X, meas.poses)]
    return float(np.sqrt(np.mean(dp ** 2))), float(np.sqrt(np.mean(np.square(dth))))


@dataclass
class Calibration:
    """A calibration: the estimated Geometry, each parameter's standard deviation [m] (the weighted fit's
    covariance scaled by its a-posteriori noise factor), the pose set's Observability, and the fit poses'
    position [m] and orientation [rad] RMS before (nominal) and after (`pose_errors`), leg residual RMS [m]."""

    legs: UpsLegs
    geometry: Geometry
    sigma: np.ndarray
    observability: Observability
    noise: Noise
    noise_factor: float
    poses: int
    before: tuple
    after: tuple
    residual_rms: tuple

    def validate(self, meas: Measurements) -> dict:
        """Pose RMS on other measurements, nominal and calibrated geometry [mm, deg]."""
        b, a = pose_errors(self.legs.nominal, meas), pose_errors(self.geometry, meas)
        return {"poses": len(meas), "pose_rms_mm_before": b[0] / MM, "pose_rms_mm_after": a[0] / MM,
                "orientation_rms_deg_before": float(np.degrees(b[1])), "orientation_rms_deg_after": float(np.degrees(a[1]))}

    def summary(self) -> dict:
        """The JSON of `parallel-dyn calibrate`: a, d, leg_offset in metres, the rest as named."""
        g, n = self.geometry, self.legs.n
        sig = self.sigma / MM
        return {"robot": self.legs.robot.name, "a": g.a.tolist(), "d": g.d.tolist(), "leg_offset": g.offset.tolist(),
                "pose_rms_mm_before": self.before[0] / MM, "pose_rms_mm_after": self.after[0] / MM,
                "orientation_rms_deg_before": float(np.degrees(self.before[1])),
                "orientation_rms_deg_after": float(np.degrees(self.after[1])),
                "leg_residual_rms_mm_before": self.residual_rms[0] / MM, "leg_residual_rms_mm_after": self.residual_rms[1] / MM,
                "noise_floor_mm": float(np.sqrt(3) * self.noise.position / MM), "noise_factor": self.noise_factor,
                "sigma_mm": {"a": sig[:3 * n].reshape(n, 3).tolist(), "d": sig[3 * n:6 * n].reshape(n, 3).tolist(),
                             "leg_offset": sig[6 * n:].tolist()},
                "change_mm": {"a": ((g.a - self.legs.nominal.a) / MM).tolist(), "d": ((g.d - self.legs.nominal.d) / MM).tolist(),
                              "leg_offset": (g.offset / MM).tolist()},
                "poses": self.poses, **self.observability.summary()}


@_one_blas_thread
def calibrate(robot, meas: Measurements, noise: Noise = Noise(), check: bool = True) -> Calibration:
    """Estimate the Geometry of a U-P-S robot (a Robot or its UpsLegs) from measurements: weighted nonlinear
    least squares on the inverse-kinematic residual from the nominal geometry. InputError names a pose set
    that leaves parameters unidentified, and (check) a line whose reading or pose is out of place."""
    from scipy.optimize import least_squares  # 0.3-0.6 s, only a calibration

    legs = as_legs(robot)
    if check:
        check_measurements(legs, meas)
    if len(meas) < MIN_POSES:
        raise InputError(f"{meas.source}: {len(meas)} poses; calibration needs at least {MIN_POSES}")
    obs = observability(legs, meas.poses, noise)
    if obs.unidentifiable:
        raise InputError(f"{meas.source}: {len(obs.unidentifiable)} of {7 * legs.n} parameters are not identifiable "
                         f"from these {len(meas)} poses (condition {obs.condition:.3g}; the data fix them to no better "
                         f"than {UNIDENTIFIED_SIGMA / MM:g} mm): {' '.join(obs.unidentifiable)}; measure poses "
                         f"spread over the workspace (`calibrate ROBOT --plan N`)")
    nominal = legs.nominal
    W = _whitening(nominal, meas.poses, noise)  # fixed: the weights hardly depend on mm changes of geometry
    m, n = len(meas), legs.n
    theta0 = nominal.vector()

    def weighted(r):
        return np.einsum("jab,jb...->ja...", W, r.reshape((m, n) + r.shape[1:])).reshape(r.shape)

    def fun(delta_mm):
        return weighted(ik_residual(nominal.with_vector(theta0 + MM * delta_mm), meas)[0])

    def jac(delta_mm):
        return weighted(ik_residual(nominal.with_vector(theta0 + MM * delta_mm), meas)[1]) * MM

    sol = least_squares(fun, np.zeros(7 * n), jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    geometry = nominal.with_vector(theta0 + MM * sol.x)
    dof = m * n - 7 * n
    factor = float(np.sqrt(2 * sol.cost / dof)) if dof > 0 else float("nan")
    _, sv, vt = np.linalg.svd(sol.jac, full_matrices=False)
    sigma = MM * factor * np.sqrt(((vt.T / sv) ** 2).sum(axis=1))
    res = [np.sqrt(np.mean(ik_residual(g, meas)[0] ** 2)) for g in (nominal, geometry)]
    return Calibration(legs, geometry, sigma, observability(legs, meas.poses, noise, geometry), noise, factor,
                       len(meas), pose_errors(nominal, meas), pose_errors(geometry, meas), tuple(map(float, res)))


# --- choosing poses ----------------------------------------------------------------------------------------
@dataclass
class Plan:
    """Poses (N, 6) chosen by O1, the nominal readings (N, n) [m] that reach them, their Observability, the
    candidates drawn and how many of the chosen the robot's inverse kinematics refused (replaced)."""

    poses: np.ndarray
    readings: np.ndarray
    observability: Observability
    candidates: int
    refused: int


def _gains(A, rows) -> np.ndarray:
    """log det gain of adding each candidate's rows (P, n, 7) to the per-leg information matrices A (n, 7, 7)
    (the matrix determinant lemma, leg by leg: log(1 + g^T A^-1 g))."""
    Ainv = np.linalg.inv(A)
    return np.log1p(np.einsum("pik,ikl,pil->pi", rows, Ainv, rows)).sum(axis=1)


def _select(rows, count: int, sweeps: int = 4) -> list:
    """Indices of `count` candidates maximising det of the information (D-optimal, O1): greedy from a small
    ridge (the first poses leave it singular), then exchanges while one improves it."""
    P, n, k = rows.shape
    outer = np.einsum("pik,pil->pikl", rows, rows)
    A = np.repeat(1e-9 * np.eye(k)[None], n, axis=0)
    free = np.ones(P, bool)
    chosen = []
    for _ in range(count):
        g = np.where(free, _gains(A, rows), -np.inf)
        b = int(np.argmax(g))
        chosen.append(b)
        free[b] = False
        A = A + outer[b]
    for _ in range(sweeps):
        swapped = False
        for pos, c in enumerate(chosen):
            A_out = A - outer[c]
            g = np.where(free, _gains(A_out, rows), -np.inf)
            b = int(np.argmax(g))
            if g[b] > _gains(A_out, rows[c:c + 1])[0] + 1e-9:
                chosen[pos], free[b], free[c] = b, False, True
                A = A_out + outer[b]
                swapped = True
        if not swapped:
            break
    return chosen


def candidates(legs: UpsLegs, pool: int, seed: int = 0, spread: float = SPREAD) -> np.ndarray:
    """Candidate poses: the corners of the robot's registered workspace box widened `spread` times about
    its centre and `pool` uniform poses in it, kept where every reading is within its stroke, the robot's
    registered `workspace_check` passes, and the legs' inverse Jacobian is conditioned within
    CONDITION_SPREAD times its condition at the box centre (readings STROKE_MARGIN inside the strokes)."""
    robot = legs.robot
    if robot.workspace_box is None:
        raise InputError(f"{robot.name}: no workspace box (robot.yaml `workspace`) to choose poses in")
    if not (np.isfinite(spread) and spread > 0):
        raise InputError(f"--spread {spread}: must be a finite factor > 0")
    c, h = (np.asarray(v, float) for v in robot.workspace_box)
    h = spread * h
    corners = np.array(list(itertools.product((-1.0, 1.0), repeat=6)))
    X = c + h * np.vstack([corners, np.random.default_rng(seed).uniform(-1, 1, (pool, 6))])
    l = legs.nominal.readings(X)
    lo, hi = legs.limits[:, 0] + STROKE_MARGIN, legs.limits[:, 1] - STROKE_MARGIN
    ok = np.all((l >= lo) & (l <= hi), axis=1)
    check = robot.closed_form("workspace_check")
    if check is not None:
        ok &= np.asarray(check(X), bool)
    g = legs.nominal
    cond = np.array([np.linalg.cond(L.inverse_jacobian(g.a, g.d, x[:3], rotation(x))) for x in np.vstack([c, X])])
    return X[ok & (cond[1:] <= CONDITION_SPREAD * cond[0])]


@_one_blas_thread
def plan(robot, count: int, pool: int = 1000, seed: int = 0, noise: Noise = Noise(), spread: float = SPREAD) -> Plan:
    """`count` measurement poses chosen by O1 among `candidates` (the workspace box widened `spread`
    times), each checked by the robot's inverse kinematics (joint limits, singularities: a refused pose is
    dropped and the choice made again)."""
    legs = as_legs(robot)
    if count < MIN_POSES:
        raise InputError(f"--plan {count}: calibration needs at least {MIN_POSES} poses")
    X = candidates(legs, pool, seed, spread)
    robot, rd = legs.robot, legs.robot.create_data()
    refused, verified = 0, set()
    while True:
        if len(X) < count:
            raise InputError(f"{robot.name}: only {len(X)} reachable candidate poses for {count}: raise the pool")
        chosen = _select(leg_rows(legs.nominal, X), count)
        bad = []
        for k in chosen:
            if k in verified:
                continue
            try:
                kinematics.inverse_kinematics(robot, rd, X[k], diagnose=False)
                verified.add(k)
            except ParallelDynError:
                bad.append(k)
        if not bad:
            break
        refused += len(bad)
        keep = np.setdiff1d(np.arange(len(X)), bad)
        verified = {int(np.searchsorted(keep, k)) for k in verified}
        X = X[keep]
    P = X[chosen]
    return Plan(P, legs.nominal.readings(P), observability(legs, P, noise), len(X) + refused, refused)


# --- synthetic measurements --------------------------------------------------------------------------------
def true_geometry(nominal: Geometry, error: float = 1.5e-3, seed: int = 0) -> Geometry:
    """A "true" robot: every a, d and offset coordinate of `nominal` moved by U(-error, error) [m]."""
    rng = np.random.default_rng(seed)
    return nominal.with_vector(nominal.vector() + rng.uniform(-error, error, 7 * nominal.n))


def synthesize(truth: Geometry, poses, noise: Noise = Noise(), seed: int = 0, quantum: float = 0.0,
               source: str = "synthetic") -> Measurements:
    """What the robot `truth` reports at the true poses (m, 6): its readings (exact, or rounded to a
    multiple of quantum [m]) and the poses measured with Gaussian noise (position per axis, orientation
    as a small rotation about a random axis, base frame; noise.leg is not added: see quantum)."""
    poses = np.atleast_2d(np.asarray(poses, float))
    rng = np.random.default_rng(seed)
    l = truth.readings(poses)
    if quantum > 0:
        l = quantum * np.round(l / quantum)
    X = poses.copy()
    X[:, :3] += rng.normal(0.0, noise.position, (len(X), 3))
    for k, w in enumerate(rng.normal(0.0, noise.orientation, (len(X), 3))):
        X[k, 3:] = pin.rpy.matrixToRpy(pin.exp3(w) @ rotation(poses[k]))
    return Measurements(l, X, source)


# --- the calibrated robot file -----------------------------------------------------------------------------
def _fmt(v) -> str:
    return " ".join(repr(float(c)) for c in v)


def write_calibrated(legs: UpsLegs, geometry: Geometry, path, note: str = "") -> Path:
    """Write the robot with `geometry` to `path`, a robot file like any other (`load_urdf`): each leg's U
    joint <origin> at a_i, the platform end of its S closure at d_i, and the leg end moved along the leg by
    the offset, so that the file's leg coordinate is the encoder reading (its IK gives what the encoders
    should read; the strokes stay in readings). The offsets are also listed in a comment. The file is read
    back and its geometry compared (InputError if the robot's description defeats this writer)."""
    robot, m = legs.robot, legs.robot.model
    root = etree.fromstring(robot.urdf_text.encode())
    joints = {el.get("name"): el for el in root.findall("joint")}
    loops = {el.get("name"): el for el in root.findall("loop_closure")}
    ends = {sp.name: sp for sp in robot.description.closures}
    for i in range(legs.n):
        j = joints[legs.u_joints[i]]
        parent = m.frames[robot.frame_id(j.find("parent").get("link"))].placement
        origin = j.find("origin")
        origin = etree.SubElement(j, "origin", rpy="0 0 0") if origin is None else origin
        origin.set("xyz", _fmt(parent.actInv(geometry.a[i])))
        spec, el = ends[legs.closures[i]], loops[legs.closures[i]]
        leg_tag = legs.leg_end[i]
        plat_tag = "link2" if leg_tag == "link1" else "link1"
        tip = legs.tips[i] + geometry.offset[i] * legs.axes[i]  # the S point along the leg: reading + o
        for tag, point in ((leg_tag, tip), (plat_tag, legs.task_placement.act(geometry.d[i]))):
            F = m.frames[robot.anchor_frame_id(getattr(spec, tag))].placement
            el.find(tag).set("xyz", _fmt(F.actInv(point)))
    text = (f" calibrated by parallel_dyn.identification.calibration{': ' + note if note else ''}; leg offsets "
            f"(true coordinate = reading + offset) [mm], folded into the S points along the legs: "
            + ", ".join(f"{jn} {o / MM:.4f}" for jn, o in zip(legs.leg_joints, geometry.offset)))
    path = save_tree(root, path, text)
    back = ups_legs(robot_from_text(path.read_text(), str(path), robot.urdf_path)).nominal
    # the file has no offsets: they are in its S points, so its s is the geometry's s + offset
    err = np.abs(np.concatenate([(back.a - geometry.a).ravel(), (back.d - geometry.d).ravel(),
                                 back.s - (geometry.s + geometry.offset)])).max()
    if err > 1e-9:
        raise InputError(f"{path}: the written robot reads back {err:.3g} m from the calibrated geometry")
    return path
