"""Importers of other robot formats into this toolkit's description (docs/description-format.md,
docs/importing.md): `epr` (Gepetto's example-parallel-robots: URDF + YAML of closures and motors), `mjcf`
(MuJoCo models with connect/weld equalities) and `urdf` (a URDF tree closed on pairs of frames, such as
onshape-to-robot's `closing_` frames). Each returns an `ImportResult`: the URDF text and notes of what was kept,
changed, dropped or warned about."""
from __future__ import annotations

from ..errors import InputError
from .common import ImportResult, check_output
from .epr import import_epr
from .mjcf import import_mjcf
from .urdf import import_urdf


# each format and the files it takes (the command line's choices)
FORMATS = dict(epr="ROBOT.urdf ROBOT.yaml", mjcf="MODEL.xml", urdf="ROBOT.urdf")


def import_file(fmt: str, files, out=None, task=None, coordinates=None, base="fixed", lock=(), actuated=None,
                closures=(), cad_tolerance=None, root_link=None) -> ImportResult:
    """Import `files` of format `fmt` (FORMATS: 'epr': ROBOT.urdf ROBOT.yaml; 'mjcf': MODEL.xml; 'urdf':
    ROBOT.urdf); `out` is where the result will be written (mesh paths relative to it); `actuated`,
    `closures`, `cad_tolerance`, `root_link`: see `import_urdf` (`cad_tolerance` also for mjcf). `out` is
    never one of `files`."""
    if fmt not in FORMATS:
        raise InputError(f"unknown import format {fmt!r}; use {', '.join(map(repr, FORMATS))}")
    if len(files) != len(FORMATS[fmt].split()):
        raise InputError(f"import {fmt}: give {FORMATS[fmt]}, got {len(files)} file(s)")
    check_output(out, files)
    for k, c in enumerate(coordinates or ()):
        if not isinstance(c, str) or not c.split():
            raise InputError(f"--coordinates #{k + 1}: {c!r} names no task coordinate; give them, e.g. 'x y z'")
    if root_link is not None and fmt in ("epr", "mjcf"):
        raise InputError(f"import {fmt}: --root is for urdf (a URDF tree to re-root)")
    if fmt == "epr":
        return import_epr(files[0], files[1], out=out, task=task, coordinates=coordinates, lock=lock or ())
    if fmt == "mjcf":
        return import_mjcf(files[0], out=out, task=task, coordinates=coordinates, base=base, lock=lock or (),
                           actuated=actuated, cad_tolerance=cad_tolerance)
    return import_urdf(files[0], out=out, actuated=actuated, closures=closures or (), task=task,
                       coordinates=coordinates, lock=lock or (), cad_tolerance=cad_tolerance, root_link=root_link)
