"""Physical validity of a URDF's numbers: link inertials, joint origins, axes and limits.

Pinocchio's URDF parser accepts a negative mass, an inertia that is not positive semi-definite, a NaN
(it drops an inertial whose mass does not parse, leaving the link massless) and an axis 0 0 0; each
then gives wrong dynamics without an error. `check_urdf` refuses them with a `DescriptionError` naming
the file and the link or joint. A massless link (no <inertial>, or mass 0 with zero inertia) and a
point mass (zero inertia) are legitimate.

Numbers that are valid but implausible load with a `PhysicsWarning` naming the links: a link heavier
than `MASS_OUTLIER_RATIO` times the median mass of the robot's other links (CAD exports give dummy
spheres at a closure 654 t), since such a body dominates every dynamic result.
"""
from __future__ import annotations

import warnings

import numpy as np
from lxml import etree

from .errors import DescriptionError

# Relative tolerance of the inertia tests: URDF numbers are printed decimals (a uniform rod's
# m l^2 / 12 has ~16 digits), so a principal moment may exceed the sum of the others by rounding.
INERTIA_RTOL = 1e-9
INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
MOVING_JOINTS = ("revolute", "continuous", "prismatic")
MASS_OUTLIER_RATIO = 1000.0  # a link this many times heavier than the median link is warned about
MIN_COUNTED_MASS = 1e-6  # [kg] lighter links (dummy frames) do not enter the median


class PhysicsWarning(UserWarning):
    """A valid but implausible number in a description (an outlier mass)."""


def check_urdf(xml, source: str = "<string>") -> None:
    """Raise DescriptionError naming `source` and the link/joint at the first physically invalid number
    of URDF text (or an lxml root element): masses [kg], inertias [kg m^2], origins [m, rad], joint
    axes and limits [rad or m]."""
    root = xml if isinstance(xml, etree._Element) else _root(xml, source)
    masses = {}
    for link in root.findall("link"):
        where = f"{source}: <link name={link.get('name')!r}>"
        for inertial in link.findall("inertial"):
            masses[link.get("name")] = _check_inertial(inertial, where)
        for shape in link.findall("visual") + link.findall("collision"):
            _check_origin(shape, f"{where}/<{shape.tag}>")  # a NaN placement breaks viewers and MJCF export
    for joint in root.findall("joint"):
        _check_joint(joint, f"{source}: <joint name={joint.get('name')!r}>")
    _warn_mass_outliers(masses, source)


def mass_outliers(masses: dict) -> dict:
    """{link: mass} of the links heavier than MASS_OUTLIER_RATIO x the median mass of the other links
    (links of at most MIN_COUNTED_MASS kg are not counted)."""
    counted = {k: m for k, m in masses.items() if m > MIN_COUNTED_MASS}
    out = {}
    for k, m in counted.items():
        others = [v for kk, v in counted.items() if kk != k]
        if others and m > MASS_OUTLIER_RATIO * float(np.median(others)):
            out[k] = m
    return out


def _warn_mass_outliers(masses, source):
    bad = mass_outliers(masses)
    if bad:
        med = float(np.median([m for m in masses.values() if m > MIN_COUNTED_MASS]))
        warnings.warn(f"{source}: implausible link mass(es) " + ", ".join(f"{k!r} {m:.4g} kg" for k, m in bad.items())
                      + f" (more than {MASS_OUTLIER_RATIO:g} x the median link mass {med:.3g} kg): they dominate "
                      f"the dynamics; check the description", PhysicsWarning, stacklevel=3)


def _root(text, source):
    try:
        return etree.fromstring(text.encode() if isinstance(text, str) else text)
    except etree.XMLSyntaxError as e:
        raise DescriptionError(f"{source}: not well-formed XML: {e}") from None


def _numbers(text, n, where):
    """n finite floats from an attribute's text (an absent attribute, None, is an error)."""
    if text is None:
        raise DescriptionError(f"{where}: missing")
    try:
        vals = np.array([float(v) for v in text.split()])
    except ValueError:
        raise DescriptionError(f"{where}: expected {n} number(s), got {text!r}") from None
    if len(vals) != n:
        raise DescriptionError(f"{where}: expected {n} number(s), got {text!r}")
    if not np.all(np.isfinite(vals)):
        raise DescriptionError(f"{where}: expected finite number(s), got {text!r}")
    return vals


def _check_origin(el, where):
    o = el.find("origin")
    if o is not None:
        for k in ("xyz", "rpy"):
            if o.get(k) is not None:  # absent: 0 0 0
                _numbers(o.get(k), 3, f"{where}/<origin> {k}")


def _check_inertial(inertial, where):
    _check_origin(inertial, f"{where}/<inertial>")
    m_el = inertial.find("mass")
    if m_el is None:
        raise DescriptionError(f"{where}/<inertial>: no <mass> (omit <inertial> for a massless link)")
    mass = float(_numbers(m_el.get("value"), 1, f"{where}/<inertial>/<mass> value")[0])
    if mass < 0:
        raise DescriptionError(f"{where}: negative mass {mass:g} kg")
    i_el = inertial.find("inertia")
    vals = dict.fromkeys(INERTIA_KEYS, 0.0)  # an absent <inertia> or moment is 0
    if i_el is not None:
        for k in INERTIA_KEYS:
            if i_el.get(k) is not None:
                vals[k] = float(_numbers(i_el.get(k), 1, f"{where}/<inertia> {k}")[0])
    I = np.array([[vals["ixx"], vals["ixy"], vals["ixz"]],
                  [vals["ixy"], vals["iyy"], vals["iyz"]],
                  [vals["ixz"], vals["iyz"], vals["izz"]]])
    problem = inertia_problem(I, mass)
    if problem:
        raise DescriptionError(f"{where}: {problem}")
    return mass


def inertia_problem(I, mass: float) -> str | None:
    """What is unphysical about the 3x3 inertia about the CoM `I` [kg m^2] of a body of `mass` [kg], or
    None: it must be finite, symmetric, positive semi-definite, its principal moments must satisfy the
    triangle inequality (each <= the sum of the other two), and it must be zero when the mass is zero."""
    I = np.asarray(I, float)
    if I.shape != (3, 3) or not np.all(np.isfinite(I)):
        return f"inertia must be a finite 3x3 matrix, got {I.tolist()}"
    scale = max(np.abs(I).max(), 1e-300)
    if np.abs(I - I.T).max() > INERTIA_RTOL * scale:
        return f"inertia is not symmetric: {I.tolist()}"
    if mass == 0:
        if np.abs(I).max() > 0:
            return f"mass 0 with a non-zero inertia {I.tolist()} kg m^2 (a massless body has no inertia)"
        return None
    lam = np.linalg.eigvalsh(I)  # ascending principal moments
    if lam[0] < -INERTIA_RTOL * scale:
        return f"inertia is not positive semi-definite (principal moments {lam.tolist()} kg m^2)"
    if lam[2] > lam[0] + lam[1] + INERTIA_RTOL * scale:
        return (f"inertia breaks the triangle inequality: principal moment {lam[2]:.6g} > {lam[0]:.6g} + "
                f"{lam[1]:.6g} kg m^2 (no rigid body has it)")
    return None


def _check_joint(joint, where):
    _check_origin(joint, where)
    jtype = joint.get("type")
    if jtype not in MOVING_JOINTS:
        return
    axis_el = joint.find("axis")
    xyz = axis_el.get("xyz") if axis_el is not None else None
    if xyz is not None:  # absent: URDF's default axis 1 0 0
        axis = _numbers(xyz, 3, f"{where}/<axis> xyz")
        if np.linalg.norm(axis) < 1e-12:
            raise DescriptionError(f"{where}: joint axis is zero ({xyz!r}); give a direction")
    lim = joint.find("limit")
    if lim is None:
        return
    bounds = []
    for k in ("lower", "upper"):
        if lim.get(k) is not None:
            bounds.append(float(_numbers(lim.get(k), 1, f"{where}/<limit> {k}")[0]))
    for k in ("effort", "velocity"):
        if lim.get(k) is not None and _numbers(lim.get(k), 1, f"{where}/<limit> {k}")[0] < 0:
            raise DescriptionError(f"{where}/<limit>: {k} must be >= 0, got {lim.get(k)}")
    if len(bounds) == 2 and bounds[0] > bounds[1] and jtype != "continuous":
        raise DescriptionError(f"{where}/<limit>: lower {bounds[0]:g} > upper {bounds[1]:g} (inverted limits)")
