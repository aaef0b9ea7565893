"""Closures that switch on and off by phase, and closures to a world pose given at run time.

A walking robot is one description whose `<phase>` elements name the closures active in each phase
(a stance foot welded to the ground, a swing foot free); `<loop_closure pose="runtime">` marks a
closure to the world whose world anchor is set when the phase starts (the foot's placed pose).
`with_phase(robot, phase, poses)` gives a view of the robot with only those closures built: every
algorithm (closure, kinematics, dynamics) then works on the view as on any robot. The view shares the
robot's Pinocchio model (so one RobotData layout fits all phases); its closure rows are its own.
"""
from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pinocchio as pin

from .description import Anchor
from .errors import InputError, UnknownNameError
from .robot import Robot


def phase_names(robot: Robot) -> tuple:
    """The robot's phase names, in description order."""
    return tuple(p.name for p in robot.description.phases)


def _as_se3(pose, where):
    if isinstance(pose, pin.SE3):
        M = pose
    else:
        a = np.asarray(pose, float)
        if a.shape != (4, 4):
            raise InputError(f"{where}: a pose is a pinocchio.SE3 or a 4x4 homogeneous matrix, got shape {a.shape}")
        M = pin.SE3(a)
    if not (np.all(np.isfinite(M.translation)) and np.all(np.isfinite(M.rotation))):
        raise InputError(f"{where}: non-finite pose")
    if not np.allclose(M.rotation @ M.rotation.T, np.eye(3), rtol=0, atol=1e-9) or np.linalg.det(M.rotation) < 0:
        raise InputError(f"{where}: the rotation is not a proper rotation matrix")
    return M


def with_phase(robot: Robot, phase: str | None = None, poses: dict | None = None) -> Robot:
    """A view of `robot` whose active closures are those of `phase` (None: every described closure), with the
    world anchors of runtime-pose closures set from `poses` {closure name: pin.SE3 or 4x4 matrix, the
    anchor frame in the world frame [m]}; a runtime closure without a pose keeps its default anchor.

    Raises UnknownNameError for an unknown phase or closure, InputError for a pose given to a closure
    that is not `pose="runtime"` or not active in the phase.
    """
    desc = robot.description
    src = desc.source
    if phase is None:
        active = [c.name for c in desc.every_closure()]
    else:
        spec = next((p for p in desc.phases if p.name == phase), None)
        if spec is None:
            raise UnknownNameError(f"{src}: unknown phase {phase!r}; phases are {list(phase_names(robot))}")
        active = list(spec.closures)
    poses = dict(poses or {})
    known = {c.name for c in desc.every_closure()}
    for name in poses:
        where = f"{src}: pose of closure {name!r} (phase {phase!r})"
        if name not in known:
            raise UnknownNameError(f"{where}: no such closure")
        if name not in desc.runtime_pose_closures:
            raise InputError(f"{where}: the closure is not declared pose=\"runtime\"")
        if name not in active:
            raise InputError(f"{where}: the closure is not active in this phase")
    closures = []
    for c in desc.every_closure():
        if c.name not in active:
            continue
        if c.name in poses:
            M = _as_se3(poses[c.name], f"{src}: pose of closure {c.name!r}")
            c = replace(c, link2=Anchor("world", tuple(M.translation.tolist()),
                                        tuple(pin.rpy.matrixToRpy(M.rotation).tolist())))
        closures.append(c)
    view = copy.copy(robot)
    view.description = replace(desc, closures=tuple(closures))
    view.rebuild_closures()
    view.phase = phase
    return view
