"""The robot object: Pinocchio model + closures + actuation + task coordinates, built once.

Follows Pinocchio's Model/Data idiom: `Robot` is immutable after loading; `robot.create_data()`
gives the scratch buffers (`RobotData`) that every algorithm takes.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .description import ClosureSpec, Description, parse
from .errors import DescriptionError, UnknownNameError

ROOT = Path(os.environ.get("PARALLEL_DYN_ROOT", Path(__file__).resolve().parents[1]))
MODELS_DIR = ROOT / "models"
URDF_DIR = ROOT / "urdf"


def normalize_name(name: str) -> str:
    """Robot and trajectory names: hyphens and underscores are interchangeable."""
    return name.strip().replace("-", "_")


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
    task_frame_id : int           the platform / end-effector frame (task `link`)
    task_names : tuple[str]
    nc : int                      number of closure rows
    """

    def __init__(self, description: Description, urdf_text: str, urdf_path: Path | None = None):
        self.description = description
        self.name = description.name
        self.urdf_text = urdf_text
        self.urdf_path = urdf_path
        src = description.source
        try:
            self.model = pin.buildModelFromXML(urdf_text)
            self.visual_model = pin.buildGeomFromUrdfString(self.model, urdf_text, pin.GeometryType.VISUAL)
        except Exception as e:  # Pinocchio raises plain RuntimeError/ValueError with terse text
            raise DescriptionError(f"{src}: Pinocchio cannot build the model: {e}") from None
        self.model.gravity.linear = np.array([0.0, 0.0, -9.81])
        m = self.model

        self.actuated_joints = description.actuated_joints
        jids = [self._joint_id(j) for j in self.actuated_joints]
        self.idx_qa = np.array([m.joints[j].idx_q for j in jids], dtype=int)
        self.idx_va = np.array([m.joints[j].idx_v for j in jids], dtype=int)
        self.idx_vp = np.setdiff1d(np.arange(m.nv), self.idx_va)
        self.S = np.zeros((len(jids), m.nv))  # actuation selection: tau = S^T tau_a
        self.S[np.arange(len(jids)), self.idx_va] = 1.0

        task = description.task
        self.task = task
        self.task_names = task.names
        self.task_frame_id = self._frame_id(task.link)
        self._task_joint = [(m.joints[self._joint_id(jc.joint)].idx_q, m.joints[self._joint_id(jc.joint)].idx_v,
                             jc.scale) for jc in task.joint_coordinates]

        self._build_closures()
        self.q_home = self._home_guess()

    def _build_closures(self, perturb_anchor=None):
        """(Re)build the Pinocchio constraint models; `perturb_anchor(SE3) -> SE3` edits every anchor
        placement (used to perturb geometry)."""
        m = self.model
        self.constraint_models = pin.StdVec_ConstraintModel()
        self.rigid_constraint_models = pin.StdVec_RigidConstraintModel()
        self.closures = []
        row = 0
        for c in self.description.closures:
            pairs = self._anchor_pairs(c)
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

    # --- names ---------------------------------------------------------------------------------
    def _joint_id(self, name):
        if not self.model.existJointName(name):
            raise UnknownNameError(f"{self.description.source}: no joint named {name!r}")
        return self.model.getJointId(name)

    def _frame_id(self, link):
        if not self.model.existBodyName(link):
            raise UnknownNameError(f"{self.description.source}: no link named {link!r}")
        return self.model.getFrameId(link, pin.FrameType.BODY)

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
        f = self.model.frames[self._frame_id(anchor.link)]
        return f.parentJoint, f.placement * local

    def _anchor_pairs(self, c: ClosureSpec):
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
        self._constraint_dynamics_ready = False
        self.q_warm = robot.q_home.copy()  # warm start of closure solves along trajectories


def copy_rigid_constraint_models(robot: Robot) -> pin.StdVec_RigidConstraintModel:
    """Independent copies of the robot's legacy constraint models (their Baumgarte gains are per copy)."""
    out = pin.StdVec_RigidConstraintModel()
    for rcm in robot.rigid_constraint_models:
        out.append(pin.RigidConstraintModel(rcm))
    return out


# --- loading ---------------------------------------------------------------------------------------
def robots() -> list[str]:
    """Names of the robots shipped in urdf/."""
    return sorted(p.stem for p in URDF_DIR.glob("*.urdf"))


def load_urdf(path) -> Robot:
    """Load a URDF file with parallel_dyn extension elements."""
    path = Path(path)
    if not path.is_file():
        raise DescriptionError(f"{path}: no such file")
    text = path.read_text()
    return Robot(parse(text, str(path)), text, path)


def load(name: str) -> Robot:
    """Load a shipped robot by name (see `robots()`); hyphens and underscores are interchangeable.
    The robot's name is the file's (a variant such as veloce_simplified keeps its own name)."""
    key = normalize_name(name)
    path = URDF_DIR / f"{key}.urdf"
    if not path.is_file():
        raise UnknownNameError(f"unknown robot {name!r}; available: {', '.join(robots())}")
    robot = load_urdf(path)
    robot.name = key
    return robot
