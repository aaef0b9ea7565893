"""The robot object: Pinocchio model + closures + actuation + task coordinates, built once.

Follows Pinocchio's Model/Data idiom: `Robot` is immutable after loading; `robot.create_data()`
gives the scratch buffers (`RobotData`) that every algorithm takes.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .description import ClosureSpec, Description, parse
from .errors import DescriptionError, UnknownNameError
from .physics_checks import check_urdf
from .spherical import merge_spherical

# Frame types an anchor or a task may name, in the order a shared name is resolved (a link first)
_FRAME_ORDER = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT, pin.FrameType.JOINT)


@dataclass(frozen=True)
class Closure:
    """One loop closure as built in Pinocchio: its spec and its rows in the stacked residual."""

    spec: ClosureSpec
    rows: slice  # rows of this closure in the stacked residual / constraint Jacobian
    n_models: int  # number of Pinocchio constraint models used (2 for a revolute closure)


class Robot:
    """A closed-chain robot.

    Attributes
    ----------
    name : str
    model : pin.Model            the kinematic tree (closures cut), gravity -z
    visual_model : pin.GeometryModel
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
    nc : int                      number of closure rows
    """

    def __init__(self, description: Description, urdf_text: str, urdf_path: Path | None = None):
        self.description = description
        self.name = description.name
        self.urdf_text = urdf_text
        self.urdf_path = urdf_path
        src = description.source
        check_urdf(urdf_text, src)  # Pinocchio accepts negative masses, NaNs, zero axes
        try:
            self.model = pin.buildModelFromXML(urdf_text)
            self.visual_model = pin.buildGeomFromUrdfString(self.model, urdf_text, pin.GeometryType.VISUAL)
        except Exception as e:  # Pinocchio raises plain RuntimeError/ValueError with terse text
            raise DescriptionError(f"{src}: Pinocchio cannot build the model: {e}") from None
        self.model, (self.visual_model,) = merge_spherical(self.model, [self.visual_model],
                                                           description.spherical_joints, src)
        self.model.gravity.linear = np.array([0.0, 0.0, -9.81])
        m = self.model
        self._apply_joint_data(description)
        for fs in description.frames:  # named frames: operational frames on their link's joint
            j, M = self._anchor_placement(fs.anchor)
            m.addFrame(pin.Frame(fs.name, j, self._frame_index(fs.anchor.link), M, pin.FrameType.OP_FRAME), False)

        self.actuated_joints = description.actuated_joints
        jids = [self._joint_id(j) for j in self.actuated_joints]
        self.idx_qa = np.array([m.joints[j].idx_q for j in jids], dtype=int)
        self.idx_va = np.array([m.joints[j].idx_v for j in jids], dtype=int)
        self.idx_vp = np.setdiff1d(np.arange(m.nv), self.idx_va)
        self.S = np.zeros((len(jids), m.nv))  # actuation selection: tau = S^T tau_a
        self.S[np.arange(len(jids)), self.idx_va] = 1.0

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
        for jn, *bounds in description.position_limits:
            if not m.existJointName(jn):
                continue  # merged into a ball joint
            iq = m.joints[m.getJointId(jn)].idx_q
            for bound, arr, inf in zip(bounds, (m.lowerPositionLimit, m.upperPositionLimit), (-np.inf, np.inf)):
                if bound is None:
                    arr[iq] = inf
        for jn, value in description.armature:
            j = m.joints[self._joint_id(jn)]
            m.armature[j.idx_v:j.idx_v + j.nv] = value

    def rebuild_closures(self, perturb_anchor=None):
        """(Re)build the Pinocchio constraint models from the description; `perturb_anchor(SE3) -> SE3`
        edits every anchor placement (used to perturb the geometry)."""
        m = self.model
        self.constraint_models = pin.StdVec_ConstraintModel()
        self.rigid_constraint_models = pin.StdVec_RigidConstraintModel()
        self.closures = []
        row = 0
        for c in self.description.closures:
            pairs = self.anchor_pairs(c)
            if perturb_anchor is not None:
                pairs = [(j1, perturb_anchor(M1), j2, perturb_anchor(M2), six) for j1, M1, j2, M2, six in pairs]
            start = row
            for j1, M1, j2, M2, six in pairs:
                if six:
                    cm = pin.FrameAnchorConstraintModel(m, j1, M1, j2, M2)
                    rcm = pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, m, j1, M1, j2, M2, pin.ReferenceFrame.LOCAL)
                    row += 6
                else:
                    cm = pin.PointAnchorConstraintModel(m, j1, M1, j2, M2)
                    rcm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, m, j1, M1, j2, M2, pin.ReferenceFrame.LOCAL)
                    row += 3
                self.constraint_models.append(pin.ConstraintModel(cm))
                rcm.name = c.name
                self.rigid_constraint_models.append(rcm)
            self.closures.append(Closure(c, slice(start, row), len(pairs)))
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
        r = Robot(self.description, self.urdf_text, self.urdf_path)
        r.name = self.name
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
        placement2, six_d)], placements in the joint frames; a revolute closure is two points on its axis."""
        j1, M1 = self._anchor_placement(c.link1)
        j2, M2 = self._anchor_placement(c.link2)
        if j1 == j2:
            raise DescriptionError(f"{self.description.source}: <loop_closure name={c.name!r}>: "
                                   f"{c.link1.link!r} and {c.link2.link!r} are on the same rigid body")
        if c.type == "spherical":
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
            q[j.idx_q:j.idx_q + j.nq] = value
        return q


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


def copy_rigid_constraint_models(robot: Robot) -> pin.StdVec_RigidConstraintModel:
    """Independent copies of the robot's legacy constraint models (their Baumgarte gains are per copy)."""
    out = pin.StdVec_RigidConstraintModel()
    for rcm in robot.rigid_constraint_models:
        out.append(pin.RigidConstraintModel(rcm))
    return out


# --- loading ---------------------------------------------------------------------------------------
def robots() -> list[str]:
    """Names of the registered robots (`parallel_dyn.registry`)."""
    from . import registry
    return registry.names()


def robot_from_text(urdf_text: str, source: str, path: Path | None = None) -> Robot:
    """A robot from URDF text with parallel_dyn extension elements; `source` names it in errors."""
    return Robot(parse(urdf_text, source), urdf_text, path)


def load_urdf(path) -> Robot:
    """Load a URDF file with parallel_dyn extension elements."""
    path = Path(path)
    if not path.is_file():
        raise DescriptionError(f"{path}: no such file")
    return robot_from_text(path.read_text(), str(path), path)


def load(name: str) -> Robot:
    """Load a registered robot by name (see `robots()`); hyphens and underscores are interchangeable.
    The robot's name is its registry name (a variant such as a simplified model keeps its own name)."""
    from . import registry
    return registry.get(name).load()
