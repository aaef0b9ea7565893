"""Import a MuJoCo model (MJCF) with `connect`/`weld` equalities closing its loops.

The model is compiled by MuJoCo (defaults, classes and units resolved; mesh files need not exist: mesh
geoms are dropped first) and written from the compiled numbers:

* a link per body: mass, CoM and full inertia (`body_ipos`, `body_iquat`, `body_inertia`); primitive
  geoms as visuals (a capsule as a cylinder); sites as `<frame>`s;
* a hinge/slide as a revolute/prismatic joint whose origin absorbs MuJoCo's reference position `ref`
  (so the joint coordinate equals `qpos`), its range as limits (none: unlimited), armature as
  `<armature>`, damping and frictionloss as `<dynamics>` (kept in the file; our dynamics ignores them);
  a ball as three revolutes and a `<spherical_joint>`; several joints of one body as a chain through
  massless links; a free joint welded to the world at its pose (`base="fixed"`) or a floating joint;
* a joint spring (stiffness) has no place in the format: the joint is locked at its `springref`, noted;
* `connect` -> spherical closure (the second anchor from the model's defining configuration, where
  MuJoCo assumes it satisfied), `weld` -> weld closure (its `relpose`), inactive ones dropped, noted;
* joint motors -> `<transmission>`s with `gear` as `mechanicalReduction`, the joint effort limit
  gear x ctrlrange; other transmissions and actuator dynamics are noted and dropped;
* `<home>`: the keyframe `home` if any, else `qpos0`, assembled.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from lxml import etree

from ..errors import DescriptionError
from .common import TASK_NAMES, ImportResult, add_closure, add_transmission, finish, fmt, lock_joints, sub


NO_LIMIT = "1e9"  # the effort / velocity limit written when the MJCF has none (URDF needs a number)


def import_mjcf(path, out=None, task=None, coordinates=None, base="fixed", lock=()) -> ImportResult:
    """Read MJCF file `path`; `task`: body/site names of the task frames (default: a site `task`, else the
    bodies named ...foot / effector); `coordinates`: their pose coordinates; `base`: 'fixed' or 'floating';
    `lock`: joints to make fixed. Raises DescriptionError naming the file."""
    import mujoco  # optional (a test extra), 0.3-0.5 s to import: only an MJCF import needs it
    path = Path(path)
    if not path.is_file():
        raise DescriptionError(f"{path}: no such file")
    result = ImportResult("")
    try:
        xml = etree.parse(str(path)).getroot()
    except etree.XMLSyntaxError as e:
        raise DescriptionError(f"{path}: not well-formed XML: {e}") from None
    dropped = _strip_files(xml)
    if dropped:
        result.notes.append(f"{dropped} mesh geoms/assets dropped (files not read: visual only, explicit inertials kept)")
    try:
        m = mujoco.MjModel.from_xml_string(etree.tostring(xml, encoding="unicode"))
    except ValueError as e:
        raise DescriptionError(f"{path}: MuJoCo cannot compile the model: {' '.join(str(e).split())}") from None
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)  # at qpos0: the configuration the equalities are defined in
    w = _Writer(m, path, base, result)
    w.bodies()
    w.equalities(d)
    w.actuators()
    if np.linalg.norm(m.opt.gravity - [0, 0, -9.81]) > 1e-9:
        result.notes.append(f"gravity {m.opt.gravity.tolist()} not kept (the toolkit uses 0 0 -9.81)")
    key = next((k for k in range(m.nkey) if mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_KEY, k) == "home"), None)
    w.home(m.key_qpos[key] if key is not None else m.qpos0)
    lock_joints(w.root, list(lock), str(path), result)
    task_frames = list(task) if task else w.default_tasks()
    for f in task_frames:
        if f not in w.frame_names:
            raise DescriptionError(f"{path}: task frame {f!r} is not a body or site")
    result.notes.append(f"task frame(s): {', '.join(task_frames)}")
    return finish(w.root, str(path), task_frames, coordinates, result, out=out)


def _strip_files(xml) -> int:
    """Remove what needs files next to the model (meshes, textures, height fields); returns the count."""
    n = 0
    for asset in xml.iter("asset"):
        for el in list(asset):
            if el.tag in ("mesh", "texture", "hfield", "skin"):
                asset.remove(el)
                n += el.tag == "mesh"
            elif el.tag == "material":
                el.attrib.pop("texture", None)
    for g in list(xml.iter("geom")):
        if g.get("type") in ("mesh", "hfield", "sdf") or g.get("mesh"):
            g.getparent().remove(g)
            n += 1
    for c in xml.iter("compiler"):
        for k in ("meshdir", "texturedir", "assetdir"):
            c.attrib.pop(k, None)
    return n


def _se3(pos, quat_wxyz):
    w, x, y, z = quat_wxyz
    return pin.SE3(pin.Quaternion(w, x, y, z).normalized().matrix(), np.array(pos, float))


def _origin(el, M: pin.SE3):
    sub(el, "origin", xyz=fmt(M.translation), rpy=fmt(pin.rpy.matrixToRpy(M.rotation)))


class _Writer:
    def __init__(self, m, path, base, result):
        import mujoco  # (optional: only an MJCF import)
        self.mj, self.m, self.path, self.base, self.result = mujoco, m, path, base, result
        self.root = etree.Element("robot", name=path.stem)
        self.name = lambda obj, i: mujoco.mj_id2name(m, obj, i)
        self.links = ["world"] + [self.name(mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in range(1, m.nbody)]
        self.joint_names = {}  # mujoco joint id -> URDF joint name(s) (3 for a ball)
        self.locked = {}  # mujoco joint id -> locked value (springs, and the free joint when fixed)
        self.frame_names = set(self.links)
        sub(self.root, "link", name="world")

    def bodies(self):
        mj, m = self.mj, self.m
        springs, armature = [], []
        for b in range(1, m.nbody):
            link = self.links[b]
            el = sub(self.root, "link", name=link)
            self._inertial(el, b)
            self._visuals(el, b)
            parent = self.links[m.body_parentid[b]]
            M = _se3(m.body_pos[b], m.body_quat[b])
            joints = [j for j in range(m.njnt) if m.jnt_bodyid[j] == b]
            if not joints:
                self._joint(f"{link}_fixed", "fixed", parent, link, M)
                continue
            for j in joints:
                if np.linalg.norm(m.jnt_pos[j]) > 1e-12:
                    raise DescriptionError(f"{self.path}: joint {self.name(mj.mjtObj.mjOBJ_JOINT, j)!r} is placed off its "
                                           f"body's origin (pos {m.jnt_pos[j].tolist()}); not supported yet")
            chain = []  # (name, type, axis, ref) of each 1-DOF joint, in order
            for j in joints:
                jn = self.name(mj.mjtObj.mjOBJ_JOINT, j) or f"{link}_{'free' if m.jnt_type[j] == 0 else 'joint'}{j}"
                t = int(m.jnt_type[j])
                if t == mj.mjtJoint.mjJNT_FREE:
                    if self.base == "fixed" and self._carries_motors(b):
                        self.result.notes.append(f"free joint {jn!r} of {link!r} welded to the world at its pose (--base floating "
                                                 f"keeps it)")
                        M = pin.SE3(d_pose(m, b))
                        parent = "world"
                        self.locked[j] = None
                    else:
                        chain.append((jn, "floating", None, 0.0, j))
                elif t == mj.mjtJoint.mjJNT_BALL:
                    names = [f"{jn}_{a}" for a in "xyz"]
                    for n, ax in zip(names, np.eye(3)):
                        chain.append((n, "revolute", ax, 0.0, j))
                    sub(self.root, "spherical_joint", name=jn, joints=" ".join(names))
                    self.joint_names[j] = jn
                    self.frame_names.add(jn)
                    if m.dof_armature[m.jnt_dofadr[j]] > 0:
                        armature.append((jn, m.dof_armature[m.jnt_dofadr[j]]))
                else:
                    kind = "revolute" if t == mj.mjtJoint.mjJNT_HINGE else "prismatic"
                    ref = float(m.qpos0[m.jnt_qposadr[j]])
                    if m.jnt_stiffness[j] > 0:
                        spring = float(m.qpos_spring[m.jnt_qposadr[j]])
                        springs.append(f"{jn} (stiffness {m.jnt_stiffness[j]:g}, locked at {spring:g})")
                        M = M * _shift(kind, m.jnt_axis[j], spring - ref)
                        self.locked[j] = spring
                        continue
                    chain.append((jn, kind, m.jnt_axis[j], ref, j))
                    self.joint_names[j] = jn
                    if m.dof_armature[m.jnt_dofadr[j]] > 0:
                        armature.append((jn, m.dof_armature[m.jnt_dofadr[j]]))
            prev = parent
            for k, (jn, kind, axis, ref, j) in enumerate(chain):
                child = link if k == len(chain) - 1 else f"{link}_{jn}_link"
                if child != link:
                    sub(self.root, "link", name=child)
                origin = (M if k == 0 else pin.SE3.Identity())
                if kind in ("revolute", "prismatic"):
                    origin = origin * _shift(kind, axis, -ref)
                jel = self._joint(jn, kind, prev, child, origin)
                if axis is not None:
                    sub(jel, "axis", xyz=fmt(axis))
                    self._limits_dynamics(jel, j, kind)
                prev = child
            if not chain:
                self._joint(f"{link}_fixed", "fixed", parent, link, M)
        for jn, a in armature:
            sub(self.root, "armature", joint=jn, value=repr(float(a)))
        if armature:
            self.result.notes.append(f"armature kept on {len(armature)} joints")
        if springs:
            self.result.notes.append("joint springs have no place in the format: locked at their spring reference: "
                                     + "; ".join(springs))
        self._sites()

    def _carries_motors(self, b) -> bool:
        """Whether a motor's joint is in the subtree of body b (a base; a free platform carries none)."""
        m = self.m
        for a in range(m.nu):
            k = m.jnt_bodyid[m.actuator_trnid[a][0]]
            while k > 0:
                if k == b:
                    return True
                k = m.body_parentid[k]
        return False

    def _joint(self, name, kind, parent, child, origin):
        el = sub(self.root, "joint", name=name, type=kind)
        _origin(el, origin)
        sub(el, "parent", link=parent)
        sub(el, "child", link=child)
        return el

    def _limits_dynamics(self, jel, j, kind):
        m = self.m
        # URDF requires effort and velocity: "unbounded" (a motor's ctrlrange replaces the effort)
        lim = sub(jel, "limit", effort=NO_LIMIT, velocity=NO_LIMIT)
        if m.jnt_limited[j] and kind != "floating":
            lim.set("lower", repr(float(m.jnt_range[j][0])))
            lim.set("upper", repr(float(m.jnt_range[j][1])))
        dof = m.jnt_dofadr[j]
        if m.dof_damping[dof] > 0 or m.dof_frictionloss[dof] > 0:
            sub(jel, "dynamics", damping=repr(float(m.dof_damping[dof])), friction=repr(float(m.dof_frictionloss[dof])))
        jel.append(lim)  # <limit> after <axis>, as usual

    def _inertial(self, el, b):
        m = self.m
        if m.body_mass[b] <= 0:
            return
        inert = sub(el, "inertial")
        R = _se3(np.zeros(3), m.body_iquat[b]).rotation
        I = R @ np.diag(m.body_inertia[b]) @ R.T
        sub(inert, "origin", xyz=fmt(m.body_ipos[b]), rpy="0 0 0")
        sub(inert, "mass", value=repr(float(m.body_mass[b])))
        I = I.tolist()
        sub(inert, "inertia", ixx=repr(I[0][0]), ixy=repr(I[0][1]), ixz=repr(I[0][2]), iyy=repr(I[1][1]),
            iyz=repr(I[1][2]), izz=repr(I[2][2]))

    def _visuals(self, el, b):
        mj, m = self.mj, self.m
        for g in range(m.ngeom):
            if m.geom_bodyid[g] != b:
                continue
            t, s = int(m.geom_type[g]), m.geom_size[g]
            G = mj.mjtGeom
            shape = {int(G.mjGEOM_SPHERE): ("sphere", {"radius": s[0]}),
                     int(G.mjGEOM_BOX): ("box", {"size": 2 * s}),
                     int(G.mjGEOM_CYLINDER): ("cylinder", {"radius": s[0], "length": 2 * s[1]}),
                     int(G.mjGEOM_CAPSULE): ("cylinder", {"radius": s[0], "length": 2 * s[1]}),
                     int(G.mjGEOM_ELLIPSOID): ("sphere", {"radius": float(np.max(s))})}.get(t)
            if shape is None:
                continue
            v = sub(el, "visual")
            _origin(v, _se3(m.geom_pos[g], m.geom_quat[g]))
            geom = sub(v, "geometry")
            sub(geom, shape[0], **{k: fmt(x) for k, x in shape[1].items()})

    def _sites(self):
        mj, m = self.mj, self.m
        self.sites = {}
        for s in range(m.nsite):
            n = self.name(mj.mjtObj.mjOBJ_SITE, s) or f"site{s}"
            fname = n if n not in self.frame_names else f"site_{n}"
            b = m.site_bodyid[s]
            sub(self.root, "frame", name=fname, link=self.links[b], xyz=fmt(m.site_pos[s]),
                rpy=fmt(pin.rpy.matrixToRpy(_se3(np.zeros(3), m.site_quat[s]).rotation)))
            self.sites[s] = fname
            self.frame_names.add(fname)

    def equalities(self, d):
        mj, m = self.mj, self.m
        skipped = []
        for e in range(m.neq):
            name = self.name(mj.mjtObj.mjOBJ_EQUALITY, e) or f"eq{e}"
            t, o1, o2, data = int(m.eq_type[e]), m.eq_obj1id[e], m.eq_obj2id[e], m.eq_data[e]
            if not m.eq_active0[e] or t not in (int(mj.mjtEq.mjEQ_CONNECT), int(mj.mjtEq.mjEQ_WELD)):
                skipped.append(name)
                continue
            sites = int(m.eq_objtype[e]) == int(mj.mjtObj.mjOBJ_SITE)
            ctype = "spherical" if t == int(mj.mjtEq.mjEQ_CONNECT) else "weld"
            if sites:
                add_closure(self.root, name, ctype, {"frame": self.sites[o1]}, {"frame": self.sites[o2]})
                continue
            M1 = pin.SE3(d_pose_data(d, o1))
            M2 = pin.SE3(d_pose_data(d, o2))
            if ctype == "spherical":
                p = M1.act(np.array(data[:3]))
                a1, a2 = np.array(data[:3]), M2.actInv(p)
                attrs = [{"xyz": fmt(a1)}, {"xyz": fmt(a2)}]
            else:
                rel = _se3(data[3:6], data[6:10]) if np.any(data[6:10]) else M1.actInv(M2)
                attrs = [{"xyz": fmt(rel.translation), "rpy": fmt(pin.rpy.matrixToRpy(rel.rotation))}, {}]
            l1, l2 = self.links[o1], self.links[o2]
            if l1 == "world":  # link1 must be a robot link
                l1, l2, attrs = l2, l1, attrs[::-1]
                if ctype == "weld":
                    rel = M2.actInv(M1)
                    attrs = [{"xyz": fmt(rel.translation), "rpy": fmt(pin.rpy.matrixToRpy(rel.rotation))}, {}]
            add_closure(self.root, name, ctype, {"link": l1, **attrs[0]}, {"link": l2, **attrs[1]})
        n = m.neq - len(skipped)
        self.result.notes.append(f"{n} equalities as loop closures" + (f"; dropped (inactive or not connect/weld): "
                                                                       f"{', '.join(skipped)}" if skipped else ""))

    def actuators(self):
        mj, m = self.mj, self.m
        notes = []
        for a in range(m.nu):
            an = self.name(mj.mjtObj.mjOBJ_ACTUATOR, a) or f"actuator{a}"
            j = m.actuator_trnid[a][0]
            if int(m.actuator_trntype[a]) != int(mj.mjtTrn.mjTRN_JOINT) or j not in self.joint_names or \
                    int(m.jnt_type[j]) == int(mj.mjtJoint.mjJNT_BALL):
                notes.append(f"{an} (not on a hinge/slide joint of the tree)")
                continue
            jn = self.joint_names[j]
            gear = float(m.actuator_gear[a][0])
            add_transmission(self.root, jn, gear, an)
            if int(m.actuator_biastype[a]) != int(mj.mjtBias.mjBIAS_NONE) or \
                    int(m.actuator_dyntype[a]) != int(mj.mjtDyn.mjDYN_NONE):
                notes.append(f"{an}: a servo / actuator dynamics, imported as an effort motor")
            if m.actuator_ctrllimited[a]:
                lim = self.root.find(f"joint[@name='{jn}']/limit")
                lim.set("effort", repr(abs(gear) * float(np.max(np.abs(m.actuator_ctrlrange[a])))))
        self.result.notes.append(f"{m.nu - len(notes)} motors (gear -> mechanicalReduction, gear x ctrlrange -> joint "
                                 f"effort limit)" + (f"; not imported: {'; '.join(notes)}" if notes else ""))

    def home(self, qpos):
        m = self.m
        h = sub(self.root, "home")
        for j, jn in self.joint_names.items():
            a = m.jnt_qposadr[j]
            if int(m.jnt_type[j]) == int(self.mj.mjtJoint.mjJNT_BALL):
                w, x, y, z = qpos[a:a + 4]
                sub(h, "joint", name=jn, value=fmt([x, y, z, w]))
            else:
                sub(h, "joint", name=jn, value=fmt(qpos[a]))

    def default_tasks(self):
        if "task" in self.frame_names and "task" not in self.links:
            return ["task"]
        for n in TASK_NAMES:
            hits = [lk for lk in self.links if lk.replace("_", "-").split("-")[-1] == n]
            if hits:
                return hits
        raise DescriptionError(f"{self.path}: no site 'task' and no body named ...{' / '.join(TASK_NAMES)}; "
                               f"give the task frame (--task)")


def _shift(kind, axis, value):
    """The joint transform of a revolute (rotation) or prismatic (translation) joint at `value`."""
    axis = np.asarray(axis, float)
    if kind == "revolute":
        return pin.SE3(pin.AngleAxis(value, axis / np.linalg.norm(axis)).matrix(), np.zeros(3))
    return pin.SE3(np.eye(3), value * axis)


def d_pose(m, b):
    """World pose (4x4) of body b at qpos0."""
    import mujoco  # optional (a test extra), 0.3-0.5 s to import: only an MJCF import needs it
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    return d_pose_data(d, b)


def d_pose_data(d, b):
    T = np.eye(4)
    T[:3, :3] = d.xmat[b].reshape(3, 3)
    T[:3, 3] = d.xpos[b]
    return T
