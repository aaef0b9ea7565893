"""The robot object: Pinocchio model + closures + actuation + task coordinates, built once.

Follows Pinocchio's Model/Data idiom: `Robot` is immutable after loading; `robot.create_data()`
gives the scratch buffers (`RobotData`) that every algorithm takes.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from lxml import etree

from .description import ClosureSpec, Description, check_link_count, check_tree_depth, parse
from .errors import DescriptionError, InputError, UnknownNameError
from .packages import filename_handler
from .physics_checks import check_urdf
from .spherical import merge_spherical

# Frame types an anchor or a task may name, in the order a shared name is resolved (a link first)
_FRAME_ORDER = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT, pin.FrameType.JOINT)

STANDARD_GRAVITY = 9.81  # [m/s^2] the gravity of a robot whose params.yaml has no `g`


class LoadWarning(UserWarning):
    """Something of a URDF that the toolkit cannot use was left out at load; the message names it."""


class MissingMeshWarning(LoadWarning):
    """A mesh named by a URDF visual cannot be found: the visual is left out (the dynamics do not use it)."""


@dataclass(frozen=True)
class Closure:
    """One loop closure as built in Pinocchio: its spec and its rows in the stacked residual."""

    spec: ClosureSpec
    rows: slice  # rows of this closure in the stacked residual / constraint Jacobian
    n_models: int  # number of Pinocchio constraint models used (2 for a revolute closure)


@dataclass(frozen=True)
class Coupling:
    """A joint coupling (`<joint_coupling>`) as built: its spec, its row (after every closure's), the
    configuration and velocity indices of its joint and of the other joint (-1: none)."""

    spec: object  # description.CouplingSpec
    row: int
    iq: int
    iv: int
    iq_with: int
    iv_with: int

    def residual(self, q) -> float:
        """(q_joint - o0) - P(q_with - o1) [rad or m]."""
        c, o = self.spec.polycoef, self.spec.origin
        x = q[self.iq_with] - o[1] if self.iq_with >= 0 else 0.0
        return float(q[self.iq] - o[0] - sum(a * x ** k for k, a in enumerate(c)))

    def slope(self, q) -> float:
        """dP/dx at q (the Jacobian entry of the other joint is its negative)."""
        c, x = self.spec.polycoef, q[self.iq_with] - self.spec.origin[1]
        return float(sum(k * a * x ** (k - 1) for k, a in enumerate(c) if k))

    def curvature(self, q) -> float:
        c, x = self.spec.polycoef, q[self.iq_with] - self.spec.origin[1]
        return float(sum(k * (k - 1) * a * x ** (k - 2) for k, a in enumerate(c) if k > 1))


def no_closed_form(kind: str):
    """A robot's closed-form solver `kind` when nothing registered one: None."""
    return None


class Robot:
    """A closed-chain robot.

    Attributes
    ----------
    name : str
    model : pin.Model            the kinematic tree (closures cut), gravity (0, 0, -gravity)
    gravity : float               magnitude of gravity [m/s^2], along -z (a registered robot: params `g`)
    visual_model : pin.GeometryModel
    visual_text : str             the URDF with its meshes' resolved files, unreadable ones left out (viz)
    description : Description    the parsed extension elements
    closures : list[Closure]
    constraint_models : pin.StdVec_ConstraintModel        new family: residuals, Jacobians
    rigid_constraint_models : pin.StdVec_RigidConstraintModel  legacy: constraintDynamics
    actuated_joints : tuple[str]  in actuated order
    idx_qa, idx_va : int arrays   configuration / velocity index of each actuated joint
    idx_vp : int array            velocity indices of the passive joints
    task_frame_id : int           the platform / end-effector frame (the first task's `link`)
    task_frames : tuple           (frame id, pose coordinates, first row) of every <task>, in task order
    task_names : tuple[str]
    reduction : float array       mechanicalReduction of each actuated joint (motor / joint position)
    S : (n_act, nv) array         actuation: tau = S^T tau_a (a unit row per joint actuator; a tendon's
                                  coefficients); Sq (n_act, nq): q_a = Sq q (`actuated_positions`)
    tendon_actuated : bool        some actuator drives several joints (`<tendon_transmission>`)
    springs : tuple of arrays     (idx_q, idx_v, stiffness, reference, damping) of the joints with a spring
                                  or a damper (`dynamics.joint_spring_forces`); empty arrays for none
    dry_friction : tuple of arrays  (idx_v, Fc [N m or N]) of the joints with dry friction (URDF `<dynamics
                                  friction>`, MJCF frictionloss), applied as -Fc tanh(v / v_smooth)
                                  (`dynamics.joint_spring_forces`); empty arrays for none
    couplings : list[Coupling]    joint couplings: constraint rows after the closures' (`closure.py`)
    nc : int                      number of constraint rows (closures, then couplings)
    closure_rows : int array or None   which rows of the constraint models' stacked residual are closure rows
                                  (a masked point keeps its axes of the three); None: every row
    closed_form : kind -> factory or None   the registered closed-form solvers (`RobotEntry.closed_form`, given
                                  by the registry when it loads the robot; a robot file has none)
    params : dict                 the numbers it was built from ({key: value}, SI: a registered robot's
                                  params.yaml with any changed values; {} for a robot file)
    workspace_box : tuple or None (center, half_width) of its registered task-space box (robot.yaml `workspace`)
    derived : dict                facts derived from the robot, each computed once on first use by the module
                                  that owns it (kinematics: Jacobian scale, idle DOFs; batch: closed-form
                                  status); emptied when the closures are rebuilt
    """

    def __init__(self, description: Description, urdf_text: str, urdf_path: Path | None = None,
                 gravity: float = STANDARD_GRAVITY, allow_outside_files: bool | None = None):
        self.description = description
        self.allow_outside_files = allow_outside_files  # meshes outside the robot's folders (packages.check_inside)
        self.name = description.name
        self.urdf_text = urdf_text
        self.urdf_path = urdf_path
        src = description.source
        # relative and package:// mesh names are looked up from the description's folder
        self.mesh_dir = Path(urdf_path).parent if urdf_path is not None else (
            Path(src).parent if Path(src).is_file() else None)
        check_urdf(urdf_text, src)  # Pinocchio accepts negative masses, NaNs, zero axes
        check_tree_depth(urdf_text, src)  # and segfaults on a chain a few thousand links deep
        # Pinocchio 4.1's constraint algorithms reject mimic joints: honoured only without closures (a
        # closed-chain robot declares them <independent_mimic>, description.parse)
        self.mimic_honoured = bool(description.mimic) and not description.closures
        try:
            self.model = pin.buildModelFromXML(urdf_text, mimic=self.mimic_honoured)
        except Exception as e:  # Pinocchio raises plain RuntimeError/ValueError with terse text
            raise DescriptionError(f"{src}: Pinocchio cannot build the model: {e}") from None
        # visual_text: the URDF whose meshes are the resolved, readable files (the viewer's yourdfpy scene)
        self.visual_model, self.visual_text = _visual_model(
            self.model, visual_urdf(urdf_text, src, self.mesh_dir, allow_outside_files), src)
        self.model, (self.visual_model,) = merge_spherical(self.model, [self.visual_model],
                                                           description.spherical_joints, src)
        self.gravity = float(gravity)
        self.model.gravity.linear = np.array([0.0, 0.0, -self.gravity])
        m = self.model
        self._apply_joint_data(description)
        for fs in description.frames:  # named frames: operational frames on their link's joint
            j, M = self._anchor_placement(fs.anchor)
            m.addFrame(pin.Frame(fs.name, j, self._frame_index(fs.anchor.link), M, pin.FrameType.OP_FRAME), False)

        self.closed_form = no_closed_form  # the registry's loader gives a registered robot its entry's
        self.params, self.workspace_box = {}, None  # (the registry's loader too)
        self.actuated_joints = description.actuated_joints
        jids = [self._joint_id(j) for j in self.actuated_joints]
        self.idx_qa = np.array([m.joints[j].idx_q for j in jids], dtype=int)
        self.idx_va = np.array([m.joints[j].idx_v for j in jids], dtype=int)
        self.idx_vp = np.setdiff1d(np.arange(m.nv), self.idx_va)
        self.S = np.zeros((len(jids), m.nv))  # actuation selection: tau = S^T tau_a
        self.S[np.arange(len(jids)), self.idx_va] = 1.0
        self.Sq = np.zeros((len(jids), m.nq))
        self.Sq[np.arange(len(jids)), self.idx_qa] = 1.0
        for t in description.tendons:  # an actuator over several joints
            self.S[t.index], self.Sq[t.index] = 0.0, 0.0
            for jn, c in t.joints:
                j = m.joints[self._joint_id(jn)]
                self.S[t.index, j.idx_v], self.Sq[t.index, j.idx_q] = c, c
        self.tendon_actuated = bool(description.tendons)
        self.springs = self._springs(description)
        self.dry_friction = self._dry_friction(description)

        self.reduction = np.array(description.reductions or [1.0] * len(jids), float)
        self.task = description.task
        self.tasks = description.tasks
        self.task_names = tuple(n for t in self.tasks for n in t.names)
        frames, row, jcs = [], 0, []
        for t in self.tasks:
            frames.append((self._frame_index(t.link), tuple(t.coordinates), row))
            row += len(t.coordinates)
            # (configuration index, velocity index, scale, row) of each joint task coordinate
            for jc in t.joint_coordinates:
                j = m.joints[self._joint_id(jc.joint)]
                jcs.append((j.idx_q, j.idx_v, jc.scale, row))
                row += 1
        self.task_frames = tuple(frames)
        self.task_frame_id = frames[0][0]
        self.task_joint_indices = tuple(jcs)

        self.rebuild_closures()
        self.q_home = self._home_guess()

    def _apply_joint_data(self, description):
        """URDF numbers Pinocchio's parser does not keep: a revolute/prismatic joint without `lower`/`upper`
        is unbounded on that side (the parser reads 0); `<armature>` values [kg m^2 or kg]."""
        m = self.model
        mimic = {jm[0] for jm in description.mimic}
        for jn, *bounds in description.position_limits:
            if not m.existJointName(jn) or jn in mimic:
                continue  # merged into a ball joint, or a mimic joint (no coordinate of its own)
            iq = m.joints[m.getJointId(jn)].idx_q
            for bound, arr, inf in zip(bounds, (m.lowerPositionLimit, m.upperPositionLimit), (-np.inf, np.inf)):
                if bound is None:
                    arr[iq] = inf
        for jn, value in description.armature:
            j = m.joints[self._joint_id(jn)]
            m.armature[j.idx_v:j.idx_v + j.nv] = value

    def _springs(self, description):
        """(idx_q, idx_v, stiffness, reference, damping) arrays of the joint springs and dampers; a damper
        on one of a ball's three revolutes is on that velocity of the ball (stiffness 0 there: a spring on
        a ball is refused by the parser)."""
        rows = []
        for s in description.springs:
            iq, iv, ball = self._velocity_of(description, s.joint)
            rows.append((iq, iv, 0.0, 0.0, s.damping) if ball else (iq, iv, s.stiffness, s.reference, s.damping))
        cols = list(zip(*rows)) if rows else [(), (), (), (), ()]
        return tuple(np.array(c, int if k < 2 else float) for k, c in enumerate(cols))

    def _dry_friction(self, description):
        """(idx_v, Fc) arrays of the joints with dry friction (one of a ball's revolutes: that velocity of the ball)."""
        rows = [(self._velocity_of(description, jn)[1], fc) for jn, fc in description.friction]
        return np.array([r[0] for r in rows], int), np.array([r[1] for r in rows], float)

    def _velocity_of(self, description, jn) -> tuple:
        """(idx_q, idx_v, in a ball) of the described 1-DOF joint jn: one of a ball's three revolutes is
        that velocity of the ball (`merge_spherical`)."""
        for sp in description.spherical_joints:
            if jn in sp.joints:
                j = self.model.joints[self._joint_id(sp.name)]
                return j.idx_q, j.idx_v + sp.joints.index(jn), True
        j = self.model.joints[self._joint_id(jn)]
        return j.idx_q, j.idx_v, False

    def rebuild_closures(self, perturb_anchor=None):
        """(Re)build the Pinocchio constraint models from the description; `perturb_anchor(SE3) -> SE3`
        edits every anchor placement (used to perturb the geometry)."""
        m = self.model
        self.derived = {}  # the closures change: so do the facts derived from them
        self.constraint_models = pin.StdVec_ConstraintModel()
        self.rigid_constraint_models = pin.StdVec_RigidConstraintModel()
        self.closures = []
        keep, raw = [], 0  # rows of the models' stacked outputs that are closure rows; how many they give
        for c in self.description.closures:
            pairs = self.anchor_pairs(c)
            if perturb_anchor is not None:
                pairs = [(j1, perturb_anchor(M1), j2, perturb_anchor(M2), six) for j1, M1, j2, M2, six in pairs]
            start = len(keep)
            for j1, M1, j2, M2, six in pairs:
                if six:
                    cm = pin.FrameAnchorConstraintModel(m, j1, M1, j2, M2)
                    rcm = pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, m, j1, M1, j2, M2, pin.ReferenceFrame.LOCAL)
                else:
                    cm = pin.PointAnchorConstraintModel(m, j1, M1, j2, M2)
                    rcm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, m, j1, M1, j2, M2, pin.ReferenceFrame.LOCAL)
                n = 6 if six else 3
                # a masked point keeps its axes' rows (Pinocchio has no masked point model: see anchor_pairs)
                keep += [raw + "xyz".index(a) for a in c.axes] if c.type == "masked_point" else range(raw, raw + n)
                raw += n
                self.constraint_models.append(pin.ConstraintModel(cm))
                rcm.name = c.name
                self.rigid_constraint_models.append(rcm)
            self.closures.append(Closure(c, slice(start, len(keep)), len(pairs)))
        self.closure_rows = None if len(keep) == raw else np.array(keep, dtype=int)
        row = len(keep)
        self.couplings = []
        for cs in self.description.couplings:
            j = m.joints[self._joint_id(cs.joint)]
            w = m.joints[self._joint_id(cs.other)] if cs.other else None
            self.couplings.append(Coupling(cs, row, j.idx_q, j.idx_v, w.idx_q if w else -1, w.idx_v if w else -1))
            row += 1
        self.nc = row

    # --- sizes --------------------------------------------------------------------------------
    @property
    def n_act(self) -> int:
        return len(self.idx_va)

    @property
    def n_task(self) -> int:
        return len(self.task_names)

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    def copy(self) -> "Robot":
        """An independent robot built from the same description (its model can be edited). Edits made
        to this robot's model (a payload, a perturbation) are not carried over."""
        r = Robot(self.description, self.urdf_text, self.urdf_path, self.gravity, self.allow_outside_files)
        r.name, r.closed_form = self.name, self.closed_form
        r.params, r.workspace_box = self.params, self.workspace_box
        return r

    def create_data(self) -> "RobotData":
        return RobotData(self)

    def __repr__(self):
        return (f"Robot({self.name!r}: nq={self.nq}, nv={self.nv}, {len(self.closures)} closures "
                f"({self.nc} rows), actuated={list(self.actuated_joints)}, task={list(self.task_names)})")

    # --- transmissions -------------------------------------------------------------------------
    def motor_positions(self, qa) -> np.ndarray:
        """Motor-side positions [rad or m] of actuated joint positions qa: reduction * qa (the encoders
        of the simulator count on this side)."""
        return self.reduction * np.asarray(qa, float)

    def actuated_positions(self, q) -> np.ndarray:
        """The actuators' coordinates q_a [rad or m] at q: the actuated joints' positions (a tendon's:
        sum of coefficient x joint position)."""
        return self.Sq @ q if self.tendon_actuated else q[self.idx_qa]

    def motor_efforts(self, tau_a) -> np.ndarray:
        """Motor-side efforts [N m or N] of actuated joint efforts tau_a: tau_a / reduction (an ideal
        transmission: the power is the same on both sides)."""
        return np.asarray(tau_a, float) / self.reduction

    # --- names ---------------------------------------------------------------------------------
    def _joint_id(self, name):
        if not self.model.existJointName(name):
            raise UnknownNameError(f"{self.description.source}: no joint named {name!r}")
        return self.model.getJointId(name)

    def frame_id(self, link: str) -> int:
        """Pinocchio frame id of the body frame of `link`."""
        if not self.model.existBodyName(link):
            raise UnknownNameError(f"{self.description.source}: no link named {link!r}")
        return self.model.getFrameId(link, pin.FrameType.BODY)

    def _frame_index(self, name: str) -> int:
        """Frame id of a link, a named frame, a fixed joint's or a joint's frame called `name`, in that order
        of preference (a link and a joint may share a name)."""
        for t in _FRAME_ORDER:
            if self.model.existFrame(name, t):
                return self.model.getFrameId(name, t)
        raise UnknownNameError(f"{self.description.source}: no link or frame named {name!r}"
                               + (" (merged into a <spherical_joint>)" if any(name in sp.joints for sp in
                                                                              self.description.spherical_joints) else ""))

    def anchor_frame_id(self, anchor) -> int:
        """Frame id an anchor is attached to (0: the world)."""
        return 0 if anchor.link == "world" else self._frame_index(anchor.link)

    def joint_q_index(self, name) -> int:
        """Configuration index of a 1-DOF joint."""
        return self.model.joints[self._joint_id(name)].idx_q

    def joint_v_index(self, name) -> int:
        return self.model.joints[self._joint_id(name)].idx_v

    # --- construction helpers ------------------------------------------------------------------
    def _anchor_placement(self, anchor):
        """(parent joint id, placement in the joint frame) of an anchor."""
        local = pin.SE3(pin.rpy.rpyToMatrix(*anchor.rpy), np.array(anchor.xyz))
        if anchor.link == "world":
            return 0, local
        f = self.model.frames[self._frame_index(anchor.link)]
        return f.parentJoint, f.placement * local

    def anchor_pairs(self, c: ClosureSpec) -> list:
        """The point (3-D) and frame (6-D) constraints of closure `c`: [(joint1, placement1, joint2,
        placement2, six_d)], placements in the joint frames; a revolute closure is two points on its axis. A
        masked point is the whole point here: the new family's rows are masked after (`closure_rows`), the
        legacy family (`constraintDynamics`, the simulated plants) holds all three rows, which is exact where
        the frames' origins coincide and the other closures keep them so along the masked-out axes (a planar
        loop's normal, a spherical mechanism's radius: what placo's masks leave out)."""
        j1, M1 = self._anchor_placement(c.link1)
        j2, M2 = self._anchor_placement(c.link2)
        if j1 == j2:
            raise DescriptionError(f"{self.description.source}: <loop_closure name={c.name!r}>: "
                                   f"{c.link1.link!r} and {c.link2.link!r} are on the same rigid body")
        if c.type in ("spherical", "masked_point"):
            return [(j1, M1, j2, M2, False)]
        if c.type == "weld":
            return [(j1, M1, j2, M2, True)]
        # revolute: two points on the common z axis
        d = pin.SE3(np.eye(3), np.array([0.0, 0.0, c.axis_length]))
        return [(j1, M1, j2, M2, False), (j1, M1 * d, j2, M2 * d, False)]

    def _home_guess(self):
        """A configuration to start closure solves from: neutral, task floating joint at its home."""
        q = pin.neutral(self.model)
        home = self.description.home
        for jname, value in home.joints:
            if any(jname in sp.joints for sp in self.description.spherical_joints):
                continue  # a ball starts at identity
            j = self.model.joints[self._joint_id(jname)]
            if j.nq == 1:  # a guess may sit a little outside the limits; a crank at 1e9 rad is no guess
                lo, hi = self.model.lowerPositionLimit[j.idx_q], self.model.upperPositionLimit[j.idx_q]
                span = hi - lo
                if not lo - span - 1e-9 <= value[0] <= hi + span + 1e-9:
                    raise DescriptionError(f"{self.description.source}: <home>/<joint name={jname!r}>: value "
                                           f"{value[0]:.6g} is far outside its limits [{lo:.6g}, {hi:.6g}]")
            q[j.idx_q:j.idx_q + j.nq] = value
        return q


def _data_layout(robot) -> tuple:
    """What a RobotData's buffers depend on: the model's sizes and the constraint models' kinds and sizes."""
    m = robot.model
    return (m.nq, m.nv, m.njoints, m.nframes, tuple((c.shortname(), c.residualSize()) for c in robot.constraint_models))


def check_data(robot: "Robot", rd) -> "RobotData":
    """`rd` when it is a RobotData that fits `robot` (made by its create_data, or by a robot of the same
    model layout and closures: a phase view, a copy); else InputError naming both (Pinocchio would raise
    an IndexError or `boost::bad_get`, or crash, on another robot's buffers)."""
    owner = getattr(rd, "robot", None)
    if owner is robot or getattr(rd, "fits", None) is robot:
        return rd
    if not isinstance(rd, RobotData):
        raise InputError(f"{robot.name}: rd must be a RobotData of this robot ({robot.name}.create_data()), got "
                         f"{type(rd).__name__}")
    if _data_layout(owner) != _data_layout(robot):
        other = (f"robot {owner.name!r}" if owner.name != robot.name else
                 f"another phase or copy of it ({len(owner.constraint_models)} constraint models, this one has "
                 f"{len(robot.constraint_models)})")
        raise InputError(f"{robot.name}: rd is a RobotData of {other}, not of this one; use this robot's create_data()")
    rd.fits = robot  # the last other robot (a phase view) found to fit: the next call is an identity test
    return rd


class RobotData:
    """Scratch buffers for one robot: Pinocchio data and constraint datas."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.data = robot.model.createData()
        self.constraint_datas = pin.StdVec_ConstraintData()
        for cm in robot.constraint_models:
            self.constraint_datas.append(cm.createData())
        self.rigid_constraint_models = copy_rigid_constraint_models(robot)  # own Baumgarte settings
        self.rigid_constraint_datas = pin.StdVec_RigidConstraintData()
        for rcm in self.rigid_constraint_models:
            self.rigid_constraint_datas.append(rcm.createData())
        self.fd_settings = None  # the dynamics.ForwardDynamicsSettings these datas are set up with, once they are
        self.q_warm = robot.q_home.copy()  # warm start of closure solves along trajectories
        self.fits = robot  # the robot (or a view of it) last checked to fit these buffers (`check_data`)


def copy_rigid_constraint_models(robot: Robot) -> pin.StdVec_RigidConstraintModel:
    """Independent copies of the robot's legacy constraint models (their Baumgarte gains are per copy)."""
    out = pin.StdVec_RigidConstraintModel()
    for rcm in robot.rigid_constraint_models:
        out.append(pin.RigidConstraintModel(rcm))
    return out


# --- meshes --------------------------------------------------------------------------------------------
_MESH_LOADER = []


def _mesh_loader():
    """One coal CachedMeshLoader per process: a mesh file is read once (an arm's meshes take seconds),
    again only when the file changes; the robots share the loaded (read-only) meshes."""
    if not _MESH_LOADER:
        _MESH_LOADER.append(coal.CachedMeshLoader())
    return _MESH_LOADER[0]


class UnreadableMeshWarning(LoadWarning):
    """A mesh file that exists but cannot be read (not a mesh, truncated): the visual is left out."""


def _visual_model(model, text: str, source: str):
    """(the visual GeometryModel of URDF `text`, the text it was built from): a mesh file the loader
    cannot read is left out with an UnreadableMeshWarning (one line: the loader's first), the other
    visuals kept."""
    try:
        return pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL, None, None, _mesh_loader()), text
    except Exception:  # assimp's multi-line error about one file: find which, drop it, keep the robot
        pass
    root = etree.fromstring(text.encode())
    for link in root.findall("link"):
        for vis in link.findall("visual"):
            mesh = vis.find("geometry/mesh")
            if mesh is None:
                continue
            try:
                _mesh_loader().load(mesh.get("filename", ""), np.ones(3))
            except Exception as e:  # noqa: BLE001 (assimp's errors are plain RuntimeErrors)
                lines = [ln.strip() for ln in str(e).splitlines() if ln.strip() and not ln.startswith(
                    ("From file:", "in function:", "at line:", "message: Could not load", "Hint:"))]
                first = lines[0] if lines else "unreadable"  # assimp's reason, without its file and line
                warnings.warn(f"{source}: link {link.get('name')!r}: mesh {mesh.get('filename')!r} cannot be read "
                              f"({first}); that visual is left out", UnreadableMeshWarning, stacklevel=5)
                link.remove(vis)
    text = etree.tostring(root, encoding="unicode")
    try:
        return pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL, None, None, _mesh_loader()), text
    except Exception as e:  # noqa: BLE001
        raise DescriptionError(f"{source}: Pinocchio cannot build the visual model: "
                               f"{(str(e).strip().splitlines() or [''])[-1]}") from None


def visual_urdf(urdf_text: str, source: str, mesh_dir: Path | None, allow_outside_files: bool | None = None) -> str:
    """The URDF text for the visual model: every `<visual>` mesh name replaced by the file it denotes
    (`packages.filename_handler`, yourdfpy's handlers: package://, file://, absolute, or relative to
    `mesh_dir`); a visual whose mesh is nowhere is dropped with a MissingMeshWarning naming the file and
    the link; a mesh outside the robot's folders is refused unless allowed (`packages.check_inside`)."""
    if "<mesh" not in urdf_text:
        return urdf_text
    root = etree.fromstring(urdf_text.encode())
    changed = False
    for link in root.findall("link"):
        for vis in link.findall("visual"):
            mesh = vis.find("geometry/mesh")
            name = mesh.get("filename", "") if mesh is not None else None
            if name is None:
                continue
            path = filename_handler(mesh_dir, f"{source}: link {link.get('name')!r}", allow_outside_files)(name)
            changed = True
            if not path:
                warnings.warn(f"{source}: link {link.get('name')!r}: mesh {name!r} not found (looked in "
                              f"{mesh_dir or 'no folder'}, ROS_PACKAGE_PATH and the installed robot-data "
                              f"packages); that visual is left out", MissingMeshWarning, stacklevel=4)
                link.remove(vis)
            else:
                mesh.set("filename", path)
    return etree.tostring(root, encoding="unicode") if changed else urdf_text


# --- serial robots ----------------------------------------------------------------------------------
SERIAL_POSE = "x y z roll pitch yaw"
UNLIMITED = 1e9  # rad: the limits of a continuous joint read as a revolute one (no stop)


def end_link(urdf_text: str, source: str = "<string>") -> str:
    """The last link of a serial chain: from the root, follow the child whose subtree holds a moving
    joint while there is exactly one such child. A chain ending in fixed frames (a tool flange, a
    sensor frame) ends at the link of its last moving joint; a gripper's fingers (two moving branches)
    end it at the hand that carries them. urdf_text: the URDF's text or its parsed root element."""
    root = etree.fromstring(urdf_text.encode()) if isinstance(urdf_text, str) else urdf_text
    children = {}
    parents = set()
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is None or c is None:
            continue
        children.setdefault(p.get("link"), []).append((c.get("link"), j.get("type") != "fixed"))
        parents.add(c.get("link"))
    roots = [lk.get("name") for lk in root.findall("link") if lk.get("name") not in parents]
    if len(roots) != 1:
        raise DescriptionError(f"{source}: {len(roots)} root links {roots}; a robot tree has one")

    def moves(link):
        return any(m or moves(c) for c, m in children.get(link, []))

    link = roots[0]
    while True:
        moving = [c for c, m in children.get(link, []) if m or moves(c)]
        if len(moving) != 1:
            return link
        link = moving[0]


def with_serial_defaults(urdf_text: str, source: str, task_link: str | None = None,
                         task_coordinates: str | None = None) -> str:
    """A plain URDF without loop closures and without a `<task>` (a serial robot) gets the defaults of
    docs/description-format.md: a continuous joint read as a revolute one without stops (limits
    +-UNLIMITED); a `<transmission>` of a fixed joint left out (LoadWarning); every revolute and prismatic joint actuated (the URDF's own `<transmission>`s first,
    in their order, then a default one for each joint they leave out: a serial chain has no passive
    joint); a `<task>` on `task_link` (default `end_link`) with `task_coordinates` (default the full
    pose x y z roll pitch yaw, or x y z for fewer than six moving joints). Other texts are returned
    unchanged (their `<task>` and actuation are their own)."""
    try:
        root = etree.fromstring(urdf_text.encode())
    except etree.XMLSyntaxError:
        return urdf_text  # parse() names the syntax error
    if root.find("loop_closure") is not None or root.find("task") is not None:
        if task_link is not None or task_coordinates is not None:
            raise DescriptionError(f"{source}: task_link / task_coordinates are for a serial URDF without a "
                                   f"<task> or <loop_closure>; this one has its own")
        return urdf_text
    for j in root.findall("joint"):
        if j.get("type") == "continuous":  # one angle (Pinocchio's continuous joint has a (cos, sin) pair)
            j.set("type", "revolute")
            lim = j.find("limit")
            if lim is None:
                lim = etree.SubElement(j, "limit", effort="0", velocity="0")
            lim.set("lower", repr(-UNLIMITED))
            lim.set("upper", repr(UNLIMITED))
    types = {j.get("name"): j.get("type") for j in root.findall("joint")}
    for tr in root.findall("transmission"):
        fixed = [tj.get("name") for tj in tr.findall("joint") if types.get(tj.get("name")) == "fixed"]
        if fixed:
            warnings.warn(f"{source}: <transmission name={tr.get('name')!r}> of the fixed joint(s) {fixed} is "
                          f"left out (nothing moves there)", LoadWarning, stacklevel=4)
            root.remove(tr)
    moving = [j.get("name") for j in root.findall("joint")  # a <mimic> joint follows its primary
              if j.get("type") in ("revolute", "prismatic") and j.find("mimic") is None]
    named = {tj.get("name") for tj in root.findall("transmission/joint")}
    for jn in moving:
        if jn not in named:
            tr = etree.SubElement(root, "transmission", name=f"{jn}_transmission")
            etree.SubElement(tr, "type").text = "transmission_interface/SimpleTransmission"
            etree.SubElement(tr, "joint", name=jn)
            etree.SubElement(etree.SubElement(tr, "actuator", name=f"{jn}_motor"), "mechanicalReduction").text = "1"
    link = task_link if task_link is not None else end_link(root, source)
    coords = task_coordinates or (SERIAL_POSE if len(moving) >= 6 else "x y z")
    etree.SubElement(root, "task", link=link, coordinates=coords)
    return etree.tostring(root, encoding="unicode")


# --- loading ---------------------------------------------------------------------------------------
def robot_from_text(urdf_text: str, source: str, path: Path | None = None, gravity: float = STANDARD_GRAVITY,
                    *, task_link: str | None = None, task_coordinates: str | None = None,
                    allow_outside_files: bool | None = None) -> Robot:
    """A robot from URDF text with parallel_dyn extension elements; `source` names it in errors;
    `gravity` [m/s^2] along -z. A serial URDF without them takes the serial defaults
    (`with_serial_defaults`, `task_link` / `task_coordinates`). `allow_outside_files`: read meshes outside
    the robot's folder and package roots (default: the environment's PARALLEL_DYN_ALLOW_OUTSIDE_FILES;
    `packages.check_inside`)."""
    check_link_count(urdf_text, source)  # before any parse: a 300,000-link file would take minutes
    urdf_text = with_serial_defaults(urdf_text, source, task_link, task_coordinates)
    return Robot(parse(urdf_text, source), urdf_text, path, gravity, allow_outside_files)


def load_urdf(path, gravity: float = STANDARD_GRAVITY, *, task_link: str | None = None,
              task_coordinates: str | None = None, allow_outside_files: bool | None = None) -> Robot:
    """Load a URDF file with parallel_dyn extension elements, or a plain serial URDF (e.g. an arm of
    example-robot-data: every joint actuated, the task on its last link or `task_link`, coordinates
    `task_coordinates` such as "x y z"); `gravity` [m/s^2] along -z. Meshes resolve against the file's
    folder, ROS_PACKAGE_PATH and the installed robot-data packages (`parallel_dyn.packages`); one outside
    them is refused unless `allow_outside_files` (`robot_from_text`)."""
    path = Path(path)
    if not path.is_file():
        raise DescriptionError(f"{path}: no such file")
    return robot_from_text(path.read_text(), str(path), path, gravity, task_link=task_link,
                           task_coordinates=task_coordinates, allow_outside_files=allow_outside_files)

