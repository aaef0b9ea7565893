"""Import a MuJoCo model (MJCF) with `connect`/`weld` equalities closing its loops.

The model is compiled by MuJoCo (defaults, classes and units resolved; mesh files need not exist: mesh
geoms are dropped first) and written from the compiled numbers:

* a link per body: mass, CoM and full inertia (`body_ipos`, `body_iquat`, `body_inertia`); primitive
  geoms as visuals (a capsule as a cylinder); sites as `<frame>`s;
* a hinge/slide as a revolute/prismatic joint whose origin absorbs MuJoCo's reference position `ref`
  (so the joint coordinate equals `qpos`) and its `pos` (a joint off its body's origin: the URDF joint
  sits at `pos`, and a fixed joint takes the body's frame back by -pos), its range as limits (none:
  unlimited), armature as `<armature>` (negative: refused), damping and frictionloss as `<dynamics>`,
  stiffness and springref as `<spring>` (the springs move: nothing is locked); a ball as three revolutes
  and a `<spherical_joint>` (its damping on each); several joints of one body as a chain through massless
  links; a free joint welded to the world at its pose (`base="fixed"`) or a floating joint;
* `connect` -> spherical closure (between bodies: the second anchor from the model's defining
  configuration, where MuJoCo assumes it satisfied; between sites: the sites), two `connect`s between
  the same two bodies at distinct points -> one revolute closure on the axis through them, or a masked
  point across that axis where CAD rounding locks the mechanism with it (`common.relax_locked_loops`:
  a spherical mechanism whose axes miss their centre by 0.1 um); `weld` ->
  weld closure (bodies: its `relpose`; sites: the sites' frames); `joint` equalities -> `<joint_coupling>`
  (the polynomial about qpos0); inactive ones dropped, noted; sub-micron gaps of site-defined closures
  that no configuration closes (CAD rounding) closed by moving the second anchor (`common.close_cad_gaps`);
* joint motors -> `<transmission>`s, motors on fixed tendons -> `<tendon_transmission>`s (the tendon's
  joints and coefficients), `gear` as `mechanicalReduction`, the joint effort limit gear x ctrlrange;
  `actuated` picks the motors (joint or actuator names) of a file that actuates every joint; other
  transmissions and actuator dynamics are noted and dropped;
* `<include>`s resolved against the model's folder;
* `<home>`: the keyframe `home` if any, else `qpos0`, assembled.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from lxml import etree

from ..errors import DescriptionError
from .common import (TASK_NAMES, ImportResult, add_closure, add_transmission, finish, fmt, lock_joints,
                     relax_locked_loops, sub)


NO_LIMIT = "1e9"  # the effort / velocity limit written when the MJCF has none (URDF needs a number)


def import_mjcf(path, out=None, task=None, coordinates=None, base="fixed", lock=(), actuated=None,
                cad_tolerance=None) -> ImportResult:
    """Read MJCF file `path`; `task`: body/site names of the task frames (default: a site `task`, else the
    bodies or sites named ...foot / effector); `coordinates`: their pose coordinates; `base`: 'fixed' or
    'floating'; `lock`: joints to make fixed; `actuated`: the joints (or actuator names) whose motors to
    keep, in that order (default: every motor); `cad_tolerance` [m]: the largest loop gap closed by moving
    an anchor, and the rounding that relaxes a locked hinge (default `common.cad_tolerance`'s). Raises
    DescriptionError naming the file."""
    import mujoco  # optional (a test extra), 0.3-0.5 s to import: only an MJCF import needs it
    path = Path(path)
    if not path.is_file():
        raise DescriptionError(f"{path}: no such file")
    result = ImportResult("")
    xml = _resolve_includes(path, set())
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
    w.actuators(actuated)
    if np.linalg.norm(m.opt.gravity - [0, 0, -9.81]) > 1e-9:
        result.notes.append(f"gravity {m.opt.gravity.tolist()} not kept (the toolkit uses 0 0 -9.81)")
    key = next((k for k in range(m.nkey) if mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_KEY, k) == "home"), None)
    w.home(m.key_qpos[key] if key is not None else m.qpos0)
    # a locked joint: no spring, no armature (a fixed joint has none), no home
    for el in w.root.findall("spring") + w.root.findall("armature") + w.root.findall("home/joint"):
        if el.get("joint", el.get("name")) in lock:
            el.getparent().remove(el)
    for jel in w.root.findall("joint"):
        if jel.get("name") in lock and jel.find("dynamics") is not None:
            jel.remove(jel.find("dynamics"))
    lock_joints(w.root, list(lock), str(path), result)
    task_frames = list(task) if task else w.default_tasks()
    for f in task_frames:
        if f not in w.frame_names:
            raise DescriptionError(f"{path}: task frame {f!r} is not a body or site")
    result.notes.append(f"task frame(s): {', '.join(task_frames)}")
    # loops between sites may stay open by CAD rounding (bodies' connects close at qpos0 by definition)
    if w.hinges:
        relax_locked_loops(w.root, str(path), task_frames, w.hinges, result, cad_tolerance)
    return finish(w.root, str(path), task_frames, coordinates, result, out=out, close_gaps=bool(w.site_closures),
                  tolerance=cad_tolerance)


def _resolve_includes(path: Path, seen: set):
    """The parsed model with every `<include file>` replaced by the included file's elements, each file
    looked up from the folder of the file that includes it (MuJoCo's rule; compiling the text would
    resolve them against the current folder)."""
    path = path.resolve()
    if path in seen:
        raise DescriptionError(f"{path}: included twice (an include cycle)")
    seen.add(path)
    try:
        xml = etree.parse(str(path)).getroot()
    except etree.XMLSyntaxError as e:
        raise DescriptionError(f"{path}: not well-formed XML: {e}") from None
    except OSError as e:
        raise DescriptionError(f"{path}: cannot read: {e}") from None
    for inc in list(xml.iter("include")):
        f = inc.get("file")
        target = path.parent / (f or "")
        if not f or not target.is_file():
            raise DescriptionError(f"{path}: <include file={f!r}>: no such file next to the model ({path.parent})")
        sub_root = _resolve_includes(target, seen)
        parent, at = inc.getparent(), inc.getparent().index(inc)
        parent.remove(inc)
        for k, el in enumerate(list(sub_root) if sub_root.tag == "mujoco" else [sub_root]):
            parent.insert(at + k, el)
    return xml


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
                nd = {int(mj.mjtJoint.mjJNT_FREE): 6, int(mj.mjtJoint.mjJNT_BALL): 3}.get(int(m.jnt_type[j]), 1)
                arm = m.dof_armature[m.jnt_dofadr[j]:m.jnt_dofadr[j] + nd]
                if np.any(arm < 0):
                    raise DescriptionError(f"{self.path}: joint {self.name(mj.mjtObj.mjOBJ_JOINT, j)!r}: negative armature "
                                           f"{arm.min():g} (a reflected inertia is >= 0)")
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
                    continue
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
                        sub(self.root, "spring", joint=jn, stiffness=repr(float(m.jnt_stiffness[j])),
                            reference=repr(spring))
                        springs.append(f"{jn} (stiffness {m.jnt_stiffness[j]:g}, reference {spring:g})")
                    chain.append((jn, kind, m.jnt_axis[j], ref, j))
                    self.joint_names[j] = jn
                    if m.dof_armature[m.jnt_dofadr[j]] > 0:
                        armature.append((jn, m.dof_armature[m.jnt_dofadr[j]]))
            prev, pending = parent, M  # pending: from the previous joint's frame to the next joint's base
            for k, (jn, kind, axis, ref, j) in enumerate(chain):
                pos = np.zeros(3) if kind == "floating" else np.array(m.jnt_pos[j], float)
                off = float(np.linalg.norm(pos)) > 1e-12  # a joint off its body's origin: its frame at pos
                child = link if k == len(chain) - 1 and not off else f"{link}_{jn}_link"
                if child != link:
                    sub(self.root, "link", name=child)
                origin = pending * pin.SE3(np.eye(3), pos)
                if kind in ("revolute", "prismatic"):
                    origin = origin * _shift(kind, axis, -ref)
                jel = self._joint(jn, kind, prev, child, origin)
                if axis is not None:
                    sub(jel, "axis", xyz=fmt(axis))
                    self._limits_dynamics(jel, j, kind)
                prev, pending = child, pin.SE3(np.eye(3), -pos)
            if not chain:
                self._joint(f"{link}_fixed", "fixed", parent, link, M)
            elif prev != link:  # back from the last joint's pos to the body's frame
                self._joint(f"{link}_offset", "fixed", prev, link, pending)
        for jn, a in armature:
            sub(self.root, "armature", joint=jn, value=repr(float(a)))
        if armature:
            self.result.notes.append(f"armature kept on {len(armature)} joints")
        if springs:
            self.result.notes.append("joint springs kept as <spring> (they move; --lock JOINT makes one rigid): "
                                     + "; ".join(springs))
        self._sites()

    def _carries_motors(self, b) -> bool:
        """Whether a motor's joint is in the subtree of body b (a base; a free platform carries none)."""
        m = self.m
        for a in range(m.nu):
            for j in self._actuator_joints(a):
                k = m.jnt_bodyid[j]
                while k > 0:
                    if k == b:
                        return True
                    k = m.body_parentid[k]
        return False

    def _actuator_joints(self, a) -> list:
        """The MuJoCo joint ids that actuator a drives (a fixed tendon's joints; [] for other transmissions)."""
        mj, m = self.mj, self.m
        t, i = int(m.actuator_trntype[a]), int(m.actuator_trnid[a][0])
        if t == int(mj.mjtTrn.mjTRN_JOINT):
            return [i]
        if t == int(mj.mjtTrn.mjTRN_TENDON) and self._fixed_tendon(i) is not None:
            return [j for j, _ in self._fixed_tendon(i)]
        return []

    def _fixed_tendon(self, t):
        """[(joint id, coefficient)] of fixed tendon t, or None for a spatial tendon."""
        mj, m = self.mj, self.m
        out = []
        for w in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t]):
            if int(m.wrap_type[w]) != int(mj.mjtWrap.mjWRAP_JOINT):
                return None
            out.append((int(m.wrap_objid[w]), float(m.wrap_prm[w])))
        return out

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
        skipped, couplings, revolute = [], 0, []
        self.site_closures = []  # closures between sites (close_cad_gaps may move their second anchor)
        self.hinges = {}  # revolute closures from two connects: {name: their masked-point forms} (relax_locked_loops)
        points = self._connect_points(d)
        merged = _axis_pairs(points)
        for e in range(m.neq):
            name = self.name(mj.mjtObj.mjOBJ_EQUALITY, e) or f"eq{e}"
            t, o1, o2, data = int(m.eq_type[e]), m.eq_obj1id[e], m.eq_obj2id[e], m.eq_data[e]
            if t == int(mj.mjtEq.mjEQ_JOINT) and m.eq_active0[e]:
                self._coupling(name, o1, o2, data)
                couplings += 1
                continue
            if not m.eq_active0[e] or t not in (int(mj.mjtEq.mjEQ_CONNECT), int(mj.mjtEq.mjEQ_WELD)):
                skipped.append(name)
                continue
            if e in merged:
                if merged[e] is not None:  # the first of two connects on one axis: one revolute closure
                    e2 = merged[e]
                    n2 = self.name(mj.mjtObj.mjOBJ_EQUALITY, e2) or f"eq{e2}"
                    (b1, p1, b2, p2), (_, p1b, _, p2b) = points[e], points[e2]
                    a1, a2 = _axis_anchor(p1, p1b), _axis_anchor(p2, p2b)
                    c = sub(self.root, "loop_closure", name=name, type="revolute",
                            axis_length=repr(float(np.linalg.norm(p1b - p1))))
                    sub(c, "link1", link=self.links[b1], **a1)
                    sub(c, "link2", link=self.links[b2], **a2)
                    sites = int(m.eq_objtype[e]) == int(mj.mjtObj.mjOBJ_SITE)
                    if sites:
                        self.site_closures.append(name)
                    self.hinges[name] = [self._across_axis(name, b1, b2, p, p_other, q2, where)
                                         for p, p_other, q2, where in
                                         ((p1, p1b, p2, self._where(e, sites)), (p1b, p1, p2b, self._where(e2, sites)))]
                    revolute.append(f"{name} + {n2}")
                continue
            sites = int(m.eq_objtype[e]) == int(mj.mjtObj.mjOBJ_SITE)
            ctype = "spherical" if t == int(mj.mjtEq.mjEQ_CONNECT) else "weld"
            if sites:
                add_closure(self.root, name, ctype, {"frame": self.sites[o1]}, {"frame": self.sites[o2]})
                self.site_closures.append(name)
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
                if ctype == "weld":  # the world's frame on body2: relpose^-1 (MuJoCo's relpose, given or from qpos0)
                    rel = rel.inverse()
                    attrs = [{"xyz": fmt(rel.translation), "rpy": fmt(pin.rpy.matrixToRpy(rel.rotation))}, {}]
            add_closure(self.root, name, ctype, {"link": l1, **attrs[0]}, {"link": l2, **attrs[1]})
        n = m.neq - len(skipped) - couplings
        self.result.notes.append(f"{n} equalities as loop closures" + (f" ({len(revolute)} revolute closures from two "
                                                                       f"connects on one axis: {', '.join(revolute)})"
                                                                       if revolute else "")
                                 + (f"; {couplings} joint equalities as <joint_coupling>" if couplings else "")
                                 + (f"; dropped (inactive or not connect/weld/joint): {', '.join(skipped)}"
                                    if skipped else ""))

    def _across_axis(self, name, b1, b2, p, p_other, p2, where) -> tuple:
        """(<loop_closure> element, what it is) of a masked point at the connect point p of body b1 (p2 on
        b2) kept across the axis through p and p_other [m, bodies' frames]: the revolute closure with its
        rows along the axis and about it dropped (what a spherical mechanism's loop needs)."""
        c = etree.Element("loop_closure", name=name, type="masked_point", axes="xy")
        sub(c, "link1", link=self.links[b1], **_axis_anchor(p, p_other))
        sub(c, "link2", link=self.links[b2], xyz=fmt(p2))
        return c, f"a masked point at {where} across the axis"

    def _where(self, e, sites) -> str:
        """The point of connect e, for the log: its first site's name, or its body and point."""
        m = self.m
        if sites:
            return repr(self.sites[m.eq_obj1id[e]])
        return f"{self.links[m.eq_obj1id[e]]!r} {np.round(m.eq_data[e][:3], 6).tolist()}"

    def _connect_points(self, d) -> dict:
        """{equality id: (body1, point on body1, body2, point on body2)} of the active connects, points in
        the bodies' frames [m] (a body-defined connect's second point from qpos0, as MuJoCo does)."""
        mj, m = self.mj, self.m
        out = {}
        for e in range(m.neq):
            if int(m.eq_type[e]) != int(mj.mjtEq.mjEQ_CONNECT) or not m.eq_active0[e]:
                continue
            o1, o2, data = m.eq_obj1id[e], m.eq_obj2id[e], m.eq_data[e]
            if int(m.eq_objtype[e]) == int(mj.mjtObj.mjOBJ_SITE):
                out[e] = (m.site_bodyid[o1], np.array(m.site_pos[o1]), m.site_bodyid[o2], np.array(m.site_pos[o2]))
            else:
                M1, M2 = pin.SE3(d_pose_data(d, o1)), pin.SE3(d_pose_data(d, o2))
                out[e] = (o1, np.array(data[:3]), o2, M2.actInv(M1.act(np.array(data[:3]))))
        return {e: v for e, v in out.items() if v[0] != 0}  # link1 must be a robot link (world: left as is)

    def _coupling(self, name, j1, j2, data):
        """A MuJoCo joint equality (y - y0) = P(x - x0), y0, x0 the joints' qpos0, as a <joint_coupling>."""
        mj, m = self.mj, self.m
        names = {j: jn for j, jn in self.joint_names.items() if int(m.jnt_type[j]) in
                 (int(mj.mjtJoint.mjJNT_HINGE), int(mj.mjtJoint.mjJNT_SLIDE))}
        for j in (j1, j2):
            if j >= 0 and j not in names:
                raise DescriptionError(f"{self.path}: joint equality {name!r}: joint "
                                       f"{self.name(mj.mjtObj.mjOBJ_JOINT, j)!r} is not a hinge or slide of the tree")
        attrs = {"joint": names[j1], "polycoef": fmt(data[:5])}
        origin = [float(m.qpos0[m.jnt_qposadr[j1]]), float(m.qpos0[m.jnt_qposadr[j2]]) if j2 >= 0 else 0.0]
        if j2 >= 0:
            attrs["with"] = names[j2]
        sub(self.root, "joint_coupling", name=name, origin=fmt(origin), **attrs)

    def actuators(self, actuated=None):
        mj, m = self.mj, self.m
        notes, kept = [], []
        names = [self.name(mj.mjtObj.mjOBJ_ACTUATOR, a) or f"actuator{a}" for a in range(m.nu)]
        order = list(range(m.nu))
        if actuated is not None:  # the motors asked for, by joint or actuator name, in that order
            by = {}
            for a in range(m.nu):
                by.setdefault(names[a], a)
                for j in self._actuator_joints(a):
                    by.setdefault(self.joint_names.get(j), a)
            missing = [n for n in actuated if n not in by]
            if missing:
                raise DescriptionError(f"{self.path}: --actuated {', '.join(map(repr, missing))}: no motor on such a joint "
                                       f"or of that name (motors: {', '.join(names) or 'none'})")
            order = list(dict.fromkeys(by[n] for n in actuated))
            dropped = [names[a] for a in range(m.nu) if a not in order]
            if dropped:
                self.result.notes.append(f"motors left out (not in --actuated; their joints passive): {', '.join(dropped)}")
        limits = {el.get("name"): el.find("limit") for el in self.root.findall("joint")}
        for a in order:
            an, gear = names[a], float(m.actuator_gear[a][0])
            t, i = int(m.actuator_trntype[a]), int(m.actuator_trnid[a][0])
            tendon = self._fixed_tendon(i) if t == int(mj.mjtTrn.mjTRN_TENDON) else None
            one = t == int(mj.mjtTrn.mjTRN_JOINT) and i in self.joint_names and \
                int(m.jnt_type[i]) != int(mj.mjtJoint.mjJNT_BALL)
            if tendon is not None and all(j in self.joint_names and int(m.jnt_type[j]) != int(mj.mjtJoint.mjJNT_BALL)
                                          for j, _ in tendon):
                if len(tendon) == 1 and tendon[0][1] != 0:  # a tendon over one joint: that joint's motor
                    i, gear, one = tendon[0][0], gear * tendon[0][1], True
                else:
                    tn = self.name(mj.mjtObj.mjOBJ_TENDON, i) or f"tendon{i}"
                    tr = sub(self.root, "tendon_transmission", name=tn)
                    for j, c in tendon:
                        sub(tr, "joint", name=self.joint_names[j], coefficient=repr(c))
                    act = sub(tr, "actuator", name=an)
                    etree.SubElement(act, "mechanicalReduction").text = repr(gear)
                    kept.append(an)
                    notes.append(f"{an}: on the fixed tendon {tn!r} over {len(tendon)} joints (<tendon_transmission>)")
                    self._servo_note(a, an, notes)
                    continue
            if not one:
                notes.append(f"{an} (not on a hinge/slide joint or a fixed tendon of the tree: not imported)")
                continue
            jn = self.joint_names[i]
            add_transmission(self.root, jn, gear, an)
            kept.append(an)
            self._servo_note(a, an, notes)
            if m.actuator_ctrllimited[a]:
                limits[jn].set("effort", repr(abs(gear) * float(np.max(np.abs(m.actuator_ctrlrange[a])))))
        if not kept:
            raise DescriptionError(f"{self.path}: no motor imported ({'; '.join(notes) or 'the model has no actuator'}); "
                                   f"a robot needs at least one")
        self.result.notes.append(f"{len(kept)} motors (gear -> mechanicalReduction, gear x ctrlrange -> joint "
                                 f"effort limit)" + (f"; {'; '.join(notes)}" if notes else ""))

    def _servo_note(self, a, an, notes):
        mj, m = self.mj, self.m
        if int(m.actuator_biastype[a]) != int(mj.mjtBias.mjBIAS_NONE) or \
                int(m.actuator_dyntype[a]) != int(mj.mjtDyn.mjDYN_NONE):
            notes.append(f"{an}: a servo / actuator dynamics, imported as an effort motor")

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
        for n in TASK_NAMES:  # a site named so (onshape-to-robot's 'effector')
            hits = [s for s in self.sites.values() if s.replace("_", "-").split("-")[-1] == n]
            if hits:
                return hits
        raise DescriptionError(f"{self.path}: no site 'task' and no body named ...{' / '.join(TASK_NAMES)}; "
                               f"give the task frame (--task)")


def _axis_pairs(points: dict) -> dict:
    """Connects that pair up on one axis: two connects between the same two bodies at distinct points
    (more than 1 mm apart). {first: second, second: None} for each pair, in equality order."""
    out, by = {}, {}
    for e, (b1, p1, b2, p2) in points.items():
        by.setdefault((b1, b2), []).append(e)
    for es in by.values():
        while len(es) >= 2:
            e1 = es.pop(0)
            e2 = next((e for e in es if np.linalg.norm(points[e][1] - points[e1][1]) > 1e-3), None)
            if e2 is None:
                continue
            es.remove(e2)
            out[e1], out[e2] = e2, None
    return out


def _axis_anchor(p, p_other) -> dict:
    """Anchor attributes at point p whose z axis points to p_other (a revolute closure's axis)."""
    z = (p_other - p) / np.linalg.norm(p_other - p)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])
    return {"xyz": fmt(p), "rpy": fmt(pin.rpy.matrixToRpy(R))}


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
