"""CENTAUROB's geometry read from the loaded robot, the closed-form configuration of a hip pose and
two foot poses (the hexapod leg IK of `parallel_dyn.legs` per leg), and the phase views.

Frames: world z up; the hip frame at the hip centre; a foot frame at the centre of its sole.
Poses are pinocchio.SE3 in the world frame [m].
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from ... import legs
from ...registry import load_params
from ...phases import phase_names, with_phase
from ...registry import load
from ...robot import Robot

LEGS = ("A", "B")
N_STRUTS = 6
PHASE_OF_STANCE = {("A", "B"): "double", ("A",): "stance_A", ("B",): "stance_B"}


def ground_closure(leg: str) -> str:
    return f"foot{leg}_ground"


class Centaurob:
    """The robot, its params and its leg geometry, built once.

    hip_points[leg] (6, 3): U-joint centres in the hip frame; foot_points[leg] (6, 3): S-joint
    centres in the foot frame [m]; `strut_index[leg]` the struts' positions in the actuated order.
    """

    def __init__(self, robot: Robot | None = None):
        self.robot = robot or load("centaurob")
        self.p = load_params("centaurob")
        m = self.robot.model
        self.phases = phase_names(self.robot)
        specs = {c.name: c for c in self.robot.description.closures}
        self.hip_points, self.foot_points, self.iq = {}, {}, {}
        jq = lambda name: m.joints[m.getJointId(name)].idx_q  # noqa: E731
        for leg in LEGS:
            self.hip_points[leg] = np.array([m.jointPlacements[m.getJointId(f"{leg}{i}_ux")].translation
                                             for i in range(1, N_STRUTS + 1)])
            self.foot_points[leg] = np.array([specs[f"{leg}{i}_S"].link2.xyz for i in range(1, N_STRUTS + 1)])
            self.iq[leg] = {k: np.array([jq(f"{leg}{i}_{k}") for i in range(1, N_STRUTS + 1)]) for k in ("ux", "uy", "l")}
            self.iq[leg]["foot"] = jq(f"foot{leg}_free")
        self.iq_hip = jq("hip_free")
        act = list(self.robot.actuated_joints)
        self.strut_index = {leg: np.array([act.index(f"{leg}{i}_l") for i in range(1, N_STRUTS + 1)]) for leg in LEGS}
        self.mass = float(sum(i.mass for i in m.inertias))

    # --- closed-form configuration ------------------------------------------------------------------
    def leg_vectors(self, hip: pin.SE3, foot: pin.SE3, leg: str) -> np.ndarray:
        """Strut vectors (6, 3) from the U joint to the S joint, hip frame [m]."""
        rel = hip.actInv(foot)
        return legs.leg_vectors(self.hip_points[leg], self.foot_points[leg], rel.translation, rel.rotation)

    def configuration(self, hip: pin.SE3, feet: dict) -> np.ndarray:
        """The full configuration q (nq,) with the hip and feet at these world poses, every loop closed
        (U joints: strut direction u = Rx(ux) Ry(uy) (0, 0, -1) in the hip frame)."""
        q = self.robot.q_home.copy()
        q[self.iq_hip:self.iq_hip + 7] = pin.SE3ToXYZQUAT(hip)
        for leg in LEGS:
            rel = hip.actInv(feet[leg])
            q[self.iq[leg]["foot"]:self.iq[leg]["foot"] + 7] = pin.SE3ToXYZQUAT(feet[leg])
            w = legs.leg_vectors(self.hip_points[leg], self.foot_points[leg], rel.translation, rel.rotation)
            n = np.linalg.norm(w, axis=1)
            q[self.iq[leg]["ux"]] = np.arctan2(w[:, 1], -w[:, 2])
            q[self.iq[leg]["uy"]] = np.arcsin(-w[:, 0] / n)
            q[self.iq[leg]["l"]] = n
        return q

    def strut_lengths(self, q) -> np.ndarray:
        """Strut lengths (12,) [m] in the actuated order, read from q."""
        return np.asarray(q)[self.robot.idx_qa]

    def hip_pose(self, q) -> pin.SE3:
        return pin.XYZQUATToSE3(np.asarray(q)[self.iq_hip:self.iq_hip + 7])

    def foot_pose(self, q, leg) -> pin.SE3:
        return pin.XYZQUATToSE3(np.asarray(q)[self.iq[leg]["foot"]:self.iq[leg]["foot"] + 7])

    # --- phases ---------------------------------------------------------------------------------------
    def view(self, stance: tuple, feet: dict) -> Robot:
        """The phase view with the stance feet (a tuple of legs) welded at their poses in `feet`."""
        phase = PHASE_OF_STANCE[tuple(sorted(stance))]
        return with_phase(self.robot, phase, {ground_closure(leg): feet[leg] for leg in stance})


def foot_pose(x, y, z, yaw, roll=0.0, pitch=0.0) -> pin.SE3:
    """World pose of a sole centre [m, rad], R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return pin.SE3(pin.rpy.rpyToMatrix(roll, pitch, yaw), np.array([x, y, z], float))
