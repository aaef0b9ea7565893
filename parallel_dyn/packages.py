"""Installed robot-data packages and the resolution of mesh file names in URDFs.

A URDF names its meshes `package://PKG/path`, `file:///abs/path`, an absolute path or a path relative
to the URDF file. `resolve_mesh` turns each into a file on this machine, looking in order at:

1. the URDF's own folder and its parents: a folder named PKG (a ROS package `PKG/urdf/x.urdf` whose
   meshes are in `PKG/meshes/`), or a folder holding PKG;
2. the folders of `ROS_PACKAGE_PATH` (os.pathsep-separated; each a package or a folder of packages);
3. the installed Python distributions that ship robot data in a share folder
   (`DATA_DISTRIBUTIONS`, e.g. example-robot-data's wheel: `<site-packages>/cmeel.prefix/share/
   example-robot-data/robots/...`, its URDFs name `package://example-robot-data/robots/...`).

**Files outside the robot.** A mesh is read (and `parallel-dyn view --html` embeds its bytes in the page)
only when its real path (symbolic links followed) lies inside the URDF's folder, the ROS package that
holds the URDF (the parent of a folder named `urdf`, the nearest folder with a package.xml, a parent
folder named PKG for `package://PKG`), a `ROS_PACKAGE_PATH` folder or an installed robot-data
share folder (`inside_roots`): `package:///../../etc/x`, a relative `../../x` or a symbolic link out
of them is refused by name, unless the user allows it (`allow_outside_files=True` to `load_urdf`, or
the environment variable PARALLEL_DYN_ALLOW_OUTSIDE_FILES=1, `parallel-dyn view --allow-outside-files`).

No ROS installation is needed. `share_dir(name)` gives an installed package's share folder, which the
registry passes to xacro as the argument of the same name (with `_` for `-`) for the robots that
declare `packages: [name]` in their robot.yaml (see registry.py).
"""
from __future__ import annotations

import functools
import logging
import os
from pathlib import Path

from .errors import DescriptionError

DATA_DISTRIBUTIONS = ("example-robot-data",)  # pip distributions shipping share/<name>/ robot data
ALLOW_OUTSIDE_ENV = "PARALLEL_DYN_ALLOW_OUTSIDE_FILES"  # "1": meshes anywhere on the machine may be read

ROS_URDF_FOLDER = "urdf"  # a ROS package's folder of URDFs (a name to compare, not this project's urdf/: registry.urdf_dir)


@functools.lru_cache(maxsize=None)
def share_dir(name: str) -> Path | None:
    """The share folder of the installed distribution `name` (e.g. `.../cmeel.prefix/share/
    example-robot-data`), found from the distribution's file list; None when not installed."""
    import importlib.metadata as md  # importlib.metadata: 20-30 ms at start-up (email, zipfile), only a package lookup needs it
    try:
        files = md.files(name) or []
    except md.PackageNotFoundError:
        return None
    for f in files:
        parts = Path(str(f)).parts
        if "share" in parts:
            k = parts.index("share")
            if len(parts) > k + 1 and parts[k + 1] == name:
                d = Path(str(f.locate())).parents[len(parts) - k - 3]
                if d.is_dir():
                    return d
    return None


def require_share_dir(name: str) -> Path:
    """`share_dir(name)`, or a DescriptionError saying how to install it."""
    d = share_dir(name)
    if d is None:
        raise DescriptionError(f"package {name!r} is not installed (pip install {name}): a robot description "
                               f"composes files from it")
    return d


def search_roots(urdf_dir: Path | None) -> list[Path]:
    """Folders in which `package://PKG/...` is looked up, in order (see the module docstring)."""
    roots = []
    if urdf_dir is not None:
        d = Path(urdf_dir).resolve()
        roots += [d, *d.parents]
    roots += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    roots += [d.parent for d in map(share_dir, DATA_DISTRIBUTIONS) if d is not None]
    return roots


def outside_files_allowed(allow: bool | None = None) -> bool:
    """`allow`, or when None the environment's PARALLEL_DYN_ALLOW_OUTSIDE_FILES (1, true, yes)."""
    if allow is not None:
        return bool(allow)
    return os.environ.get(ALLOW_OUTSIDE_ENV, "").strip().lower() in ("1", "true", "yes")


def inside_roots(filename: str, urdf_dir: Path | None) -> list[Path]:
    """The folders (real paths) a URDF's mesh `filename` may be read from: the URDF's folder, the ROS
    package holding it (the parent of a folder named `urdf`, the nearest folder with a package.xml, for
    package://PKG a parent folder named PKG), ROS_PACKAGE_PATH, the installed robot-data share folders."""
    roots = []
    if urdf_dir is not None:
        d = Path(os.path.realpath(urdf_dir))
        roots.append(d)
        if d.name == ROS_URDF_FOLDER:  # a ROS package's PKG/urdf/x.urdf, its meshes in PKG/meshes (`../meshes/a.stl`)
            roots.append(d.parent)
        roots += [p for p in (d, *d.parents) if (p / "package.xml").is_file()][:1]  # the ROS package holding it
        if filename.startswith("package://"):
            pkg = filename[len("package://"):].partition("/")[0]
            roots += [p for p in d.parents if pkg and p.name == pkg]
    roots += [Path(os.path.realpath(p)) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    roots += [Path(os.path.realpath(d)) for d in map(share_dir, DATA_DISTRIBUTIONS) if d is not None]
    return roots


def check_inside(path: Path, filename: str, urdf_dir: Path | None, what: str, allow: bool | None = None) -> Path:
    """`path` (the file `filename` resolved to) when its real path lies in `inside_roots`, or the user
    allows files outside (`outside_files_allowed`); else DescriptionError naming `what` and the file. A robot
    given as text without a file (urdf_dir None: an importer's result in memory) has no folder to be inside:
    its meshes are taken as given."""
    real = Path(os.path.realpath(path))
    if urdf_dir is None or outside_files_allowed(allow) or any(real == r or r in real.parents for r in inside_roots(filename, urdf_dir)):
        return path
    raise DescriptionError(f"{what}: mesh {filename!r} is {real}, outside the robot's folder and package roots; "
                           f"refused (allow it with load_urdf(..., allow_outside_files=True) or "
                           f"{ALLOW_OUTSIDE_ENV}=1)")


def yourdfpy_urdf():
    """The module yourdfpy.urdf (URDF, filename handlers), its logger passing only errors: it logs a
    warning per unresolved file, which the loader's own warning already names once, with its link."""
    from yourdfpy import urdf as yu  # yourdfpy imports trimesh (~1 s): only meshes need it
    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    return yu


def _handlers(filename: str, urdf_dir: Path | None) -> list:
    """yourdfpy filename handlers giving the candidate files of `filename` in the module docstring's order."""
    yu = yourdfpy_urdf()
    if not filename.startswith("package://"):  # file://, absolute, or relative to the URDF's folder
        return [yu.filename_handler_ignore_directive if urdf_dir is None else
                functools.partial(yu.filename_handler_relative, dir=str(urdf_dir))]
    pkg = filename[len("package://"):].partition("/")[0]
    hs = []
    for root in search_roots(urdf_dir):
        if root.name == pkg or not pkg:  # root is PKG (or `package:///x`): root/x
            hs.append(functools.partial(yu.filename_handler_relative, dir=str(root)))
        if pkg:  # root holds PKG: root/PKG/x (".." kept, for check_inside to see where it leads)
            hs.append(lambda fname, root=str(root): os.path.join(root, yu.filename_handler_ignore_directive(fname)))
    return hs


def resolve_mesh(filename: str, urdf_dir: Path | None) -> Path | None:
    """The file (real path) a URDF mesh name denotes, found by yourdfpy's `filename_handler_meta` over the
    candidates of the module docstring; None when it is nowhere to be found."""
    found = yourdfpy_urdf().filename_handler_meta(filename, _handlers(filename, urdf_dir))
    # meta returns its input when no candidate exists: a relative name must not be found from the cwd
    if found == filename and not os.path.isabs(found) or not os.path.isfile(found):
        return None
    return Path(found).resolve()


def filename_handler(urdf_dir: Path | None, what: str, allow: bool | None = None):
    """A yourdfpy `filename_handler` (fname -> file name) for a URDF in `urdf_dir`: `resolve_mesh`, then
    `check_inside` (DescriptionError for a file outside the robot's roots unless allowed); "" for a
    file not found (yourdfpy leaves that geometry out)."""
    def handler(fname: str) -> str:
        path = resolve_mesh(fname, urdf_dir)
        return "" if path is None else str(check_inside(path, fname, urdf_dir, what, allow))
    return handler


