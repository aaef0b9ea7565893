"""Write identified standard parameters into a robot file (the URDF with its extension elements) that
loads like any other (`parallel_dyn.load_urdf`): each joint's body inertia on its first link (the other
links merged into that body lose their <inertial>), rotor inertias as <armature>, viscous and Coulomb
friction as the actuated joints' <dynamics damping friction> (both act in the model: a damper and dry
friction smoothed as tanh(v / 1e-3), `dynamics.joint_spring_forces`), offsets in a comment. `save_tree`
writes an edited tree (also the kinematic calibration's robot file, calibration.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from lxml import etree

from ..errors import InputError
from ..physics_checks import inertia_problem
from ..robot import Robot


def body_links(robot: Robot) -> list[list[tuple[str, pin.SE3]]]:
    """Per joint 1..njoints-1: the links it moves, (name, placement in the joint frame), first the one
    Pinocchio names the body after."""
    m = robot.model
    out = [[] for _ in range(m.njoints - 1)]
    for f in m.frames:
        if f.type == pin.FrameType.BODY and f.parentJoint > 0:
            out[f.parentJoint - 1].append((f.name, f.placement))
    return out


def inertias(theta_tree) -> list[pin.Inertia]:
    """pin.Inertia of each joint's body from its 10 dynamic parameters (regressor.PARAM_SUFFIXES)."""
    p = np.asarray(theta_tree, float).reshape(-1, 10)
    return [pin.Inertia.FromDynamicParameters(row) for row in p]


def problems(robot: Robot, theta_tree) -> list[str]:
    """The bodies whose identified inertia is not physical (mass < 0, inertia about the CoM not positive
    semi-definite or outside the triangle inequality), one line each."""
    names = [links[0][0] if links else robot.model.names[j + 1] for j, links in enumerate(body_links(robot))]
    out = []
    for name, Y in zip(names, inertias(theta_tree)):
        if Y.mass < 0:
            out.append(f"{name}: mass {Y.mass:.4g} kg < 0")
        elif Y.mass > 0:
            bad = inertia_problem(Y.inertia, Y.mass)
            if bad:
                out.append(f"{name}: {bad}")
    return out


def _fmt(x) -> str:
    return repr(float(x))


def write_robot(robot: Robot, model, theta, path, note: str = "") -> Path:
    """Write `robot` with the standard parameters theta (over model.names, `IdentificationModel`) to `path`.
    Raises InputError naming the bodies whose parameters are not physical (identify with consistent=True)."""
    theta = np.asarray(theta, float)
    tree = theta[:model.n_tree]
    bad = problems(robot, tree)
    if bad:
        raise InputError(f"{len(bad)} identified bodies are not physical ({'; '.join(bad[:4])}): identify with "
                         f"--consistent for a physically consistent estimate")
    root = etree.fromstring(robot.urdf_text.encode())
    links = {el.get("name"): el for el in root.findall("link")}
    for Y, body in zip(inertias(tree), body_links(robot)):
        for k, (name, placement) in enumerate(body):
            el = links.get(name)
            if el is None:
                continue
            for old in el.findall("inertial"):
                el.remove(old)
            if k or Y.mass <= 0:
                continue
            Yl = placement.inverse().act(Y)  # in the link's frame
            ine = etree.SubElement(el, "inertial")
            etree.SubElement(ine, "origin", xyz=" ".join(_fmt(c) for c in Yl.lever), rpy="0 0 0")
            etree.SubElement(ine, "mass", value=_fmt(Yl.mass))
            I = Yl.inertia
            etree.SubElement(ine, "inertia", ixx=_fmt(I[0, 0]), ixy=_fmt(I[0, 1]), ixz=_fmt(I[0, 2]),
                             iyy=_fmt(I[1, 1]), iyz=_fmt(I[1, 2]), izz=_fmt(I[2, 2]))
    values = dict(zip(model.names, theta))
    joints = {el.get("name"): el for el in root.findall("joint")}
    for old in root.findall("armature"):
        if old.get("joint") in robot.actuated_joints:
            root.remove(old)
    offsets = []
    for jn in robot.actuated_joints:
        if f"{jn}.Ia" in values and values[f"{jn}.Ia"] != 0:
            etree.SubElement(root, "armature", joint=jn, value=_fmt(values[f"{jn}.Ia"]))
        if f"{jn}.Fv" in values and jn in joints:
            dyn = joints[jn].find("dynamics")
            dyn = etree.SubElement(joints[jn], "dynamics") if dyn is None else dyn
            dyn.set("damping", _fmt(max(values[f"{jn}.Fv"], 0.0)))
            dyn.set("friction", _fmt(max(values[f"{jn}.Fc"], 0.0)))
        if f"{jn}.off" in values:
            offsets.append(f"{jn} {values[f'{jn}.off']:.6g}")
    text = f" identified by parallel_dyn.identification{': ' + note if note else ''}"
    if offsets:
        text += f"; effort offsets [N m or N]: {', '.join(offsets)}"
    return save_tree(root, path, text)


def save_tree(root, path, comment: str) -> Path:
    """Write a robot file's edited URDF tree `root` to `path` (folders made), `comment` first in it."""
    root.insert(0, etree.Comment(comment.replace("--", "- -") + " "))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="utf-8"))
    return path
