"""Plant families: the reduced-coordinate plants a robot can run on, tried in the order registered.

A family is a `Family` record: its name, `fits(robot, q)` (the layout its compiled plant takes, or
ReducedPlantUnavailable saying which joint or closure does not fit) and `compiled(mod, plant, options,
layout, q, v, h, tau_applied, frame_pose)` (the C++ plant, a `Stepper` of parallel_dyn.native, on the
run's arrays). `register(family)` adds one; a layout's `kind` names the family that made it.

A family is one module here (`NAME`, `DOC`, `fits`, `compiled`): the specialised ones come first
(translating.py: Delta type, ups.py: U-P-S platforms; readers.py holds what they read off a model), and the
generic one (generic.py: any tree with holonomic closures) last: every robot fits it, so `plant="auto"` always has an exact plant when the compiled module is there.

    layout(robot, q)                 # the first family's layout that fits
    compiled_plant(mod, plant, o, layout, q, v, h, tau_applied, frame_pose)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ...errors import InputError, ReducedPlantUnavailable
from . import generic, translating, ups


@dataclass(frozen=True)
class Family:
    """One plant family: `fits(robot, q) -> layout` (raises ReducedPlantUnavailable) and
    `compiled(mod, plant, o, layout, q, v, h, tau_applied, frame_pose) -> handle`."""

    name: str
    fits: Callable
    compiled: Callable
    doc: str = ""


_FAMILIES: dict[str, Family] = {}


def register(family: Family, *, last: bool = False) -> Family:
    """Add `family`, tried before the generic family unless `last`; one of the same name is replaced in
    its place (the order the families are tried in is kept)."""
    global _FAMILIES
    if family.name in _FAMILIES:
        _FAMILIES = {n: family if n == family.name else f for n, f in _FAMILIES.items()}
        return family
    items = list(_FAMILIES.items())
    if last or not items or items[-1][0] != "generic":
        items.append((family.name, family))
    else:
        items.insert(len(items) - 1, (family.name, family))
    _FAMILIES = dict(items)
    return family


def families() -> tuple[Family, ...]:
    """The registered families, in the order they are tried."""
    return tuple(_FAMILIES.values())


def get(name: str) -> Family:
    """The family called `name`; InputError lists the registered ones."""
    try:
        return _FAMILIES[name]
    except KeyError:
        raise InputError(f"unknown plant family {name!r}; registered: {', '.join(_FAMILIES)}") from None


def layout(robot, q, only=None):
    """The layout of the first registered family (or of the family, or families in order, `only`) that
    fits `robot` at the consistent configuration q; ReducedPlantUnavailable gives each family's reason
    otherwise."""
    reasons = []
    names = [only] if isinstance(only, str) else only
    for fam in ([get(n) for n in names] if names else families()):
        try:
            return fam.fits(robot, q)
        except ReducedPlantUnavailable as e:
            reasons.append(str(e).split(": ", 1)[-1])
    raise ReducedPlantUnavailable(f"{robot.name}: no reduced plant applies: " + "; ".join(reasons))


def compiled_plant(mod, plant, o, layout, q, v, h: float, tau_applied, frame_pose):
    """The compiled plant of `layout`'s family on a run's `plant` and arrays (see Family.compiled)."""
    return get(layout.kind).compiled(mod, plant, o, layout, q, v, h, tau_applied, frame_pose)


def _register_builtin():
    for family in (translating, ups, generic):
        register(Family(family.NAME, family.fits, family.compiled, family.DOC), last=family is generic)


_register_builtin()
