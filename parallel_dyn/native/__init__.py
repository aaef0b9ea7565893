"""Compiled hot-loop pieces, built on first use against the installed `pin` wheel.

The simulator's hot loop calls Pinocchio once or twice per integration step; from Python each of those
calls, and the numpy arithmetic around them, costs a few microseconds of interpreter and binding
overhead, as much as the four-bar's whole dynamics. These run in C++, each the same operations as
its Python definition (which stays the reference and the fallback; tests/test_native.py compares them):

- `PlantStepper` (simulation_loop.cpp): one control period of the plant (saturation, friction,
  `constraintDynamics`, semi-implicit Euler, every substep) in one call;
- `ClosedLoop` (simulation_loop.cpp): the whole control loop (sensors, law, plant, logs) over a
  segment of periods, for a law that has a C++ form;
- `GenericPlant` (generic_plant.cpp): any tree with holonomic closures in reduced coordinates (the
  independent velocities by a pivoted Gram-Schmidt on the closure Jacobian, the dependent joints by
  Newton, Kane's sums); `TranslatingPlant`, `UpsPlant` (translating_plant.cpp, ups_plant.cpp on
  reduced_plant.hpp): faster closed forms of the same for Delta-type robots and U-P-S platforms
  (simulation/plants registers the families, reduced.py reads which a model fits; their definition is
  constraintDynamics, tests/test_generic_plant.py and test_reduced_plant.py compare them);
- `PDLaw`, `L1Law` (laws.cpp): the PD and L1 / extended L1 laws, on the controllers' own arrays
  (laws.py binds a controller class to its law);
- `Hexapod`, `HexapodCTCLaw` (hexapod_ctc.cpp): a 6-UPS hexapod's leg kinematics, redundant direct
  kinematics and control-coordinate dynamic model, and the extended computed-torque law on them (a
  robot's case package binds them to its Python definitions).

`simulation.simulate` uses them with `SimulationOptions.engine` "auto" (the default) or "native"
(parallel_dyn/simulation/engines.py).

It is compiled, once per source / Pinocchio / Python version, with the machine's C++ compiler against
the headers and libraries that the `pin`, `cmeel-boost` and `cmeel-eigen` wheels install, with the
compile definitions that Pinocchio's installed CMake configuration exports (`build_configuration`), so
it always matches the Pinocchio that Python imports. The result is cached in `$PARALLEL_DYN_CACHE`
(default `~/.cache/parallel_dyn`), and so is each source's object (`objects/`, named by a hash of the
source, the headers and the flags: a rebuild after an edit compiles the edited sources only); `parallel-dyn build-native` builds it ahead of time. When it cannot
be built (no compiler, say: `NativeBuildError`), `available()` is False with the reason in
`unavailable_reason()`, and the simulator falls back to Python. `PARALLEL_DYN_NATIVE=0` in the
environment turns it off.

A cached module is verified before it is loaded: importing a truncated shared library ends the
process with SIGBUS (the loader maps pages past the end of the file), which no `try` can catch. The
build records the module's size and SHA-256 beside it (`.sha256`); a module whose bytes differ is
rebuilt (or, when building is not allowed, reported by `unavailable_reason()` and not loaded). A module
cached before these records existed is checked for a complete ELF image, then recorded.
"""
from __future__ import annotations

import contextlib
import fcntl  # (POSIX; the pin wheels this builds against are Linux/macOS)
import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import re
import shutil
import struct
import subprocess
import sys
import sysconfig
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pinocchio as pin

from ..errors import NativeBuildError

SOURCES = [Path(__file__).with_name(f) for f in ("module.cpp", "simulation_loop.cpp", "laws.cpp", "hexapod_ctc.cpp",
                                                  "translating_plant.cpp", "ups_plant.cpp", "generic_plant.cpp",
                                                  "joint_inertia.cpp")]
HEADERS = [Path(__file__).with_name(f) for f in ("buffers.hpp", "law.hpp", "stepper.hpp", "reduced_plant.hpp",
                                                  "joint_inertia.hpp")]
SOURCE_DIR = Path(__file__).parent
MODULE = "_native"
TARGET = "pinocchio::pinocchio_default"  # the CMake target of the library the module links
# Our own flags. The compile definitions and include directories come from Pinocchio's installed CMake
# configuration (`build_configuration`): the Model/Data layout depends on them. No -march: Eigen's
# alignment must stay that of the wheel (16 bytes), or the Model we are handed would be read with the
# wrong layout. Warnings are on for our sources; third-party headers come in as -isystem (silent).
FLAGS = ["-O3", "-std=c++17", "-shared", "-fPIC", "-DNDEBUG", "-Wall", "-Wextra"]

_module = None
_failure: str | None = None  # why the module is unavailable, once that is known


def prefix() -> Path:
    """The cmeel prefix that holds Pinocchio's headers and libraries (the one of the imported pinocchio)."""
    for p in Path(pin.__file__).resolve().parents:
        if p.name == "cmeel.prefix" and (p / "include" / "pinocchio").is_dir():
            return p
    for p in map(Path, sys.path):
        if (p / "cmeel.prefix" / "include" / "pinocchio").is_dir():
            return p / "cmeel.prefix"
    raise NativeBuildError("parallel_dyn.native: no cmeel.prefix/include/pinocchio on sys.path "
                     "(Pinocchio must come from the `pin` wheel)")


def cache_dir() -> Path:
    """Where built modules are kept: $PARALLEL_DYN_CACHE/native, else ~/.cache/parallel_dyn/native, else
    (no writable home) the temporary directory."""
    if "PARALLEL_DYN_CACHE" in os.environ:
        return Path(os.environ["PARALLEL_DYN_CACHE"]) / "native"
    home = Path.home() / ".cache" / "parallel_dyn" / "native"
    try:
        home.mkdir(parents=True, exist_ok=True)
        return home
    except OSError:
        return Path(tempfile.gettempdir()) / f"parallel_dyn-{os.getuid()}" / "native"


def _compiler() -> str:
    cxx = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")
    if not cxx:
        raise NativeBuildError("parallel_dyn.native: no C++ compiler (set CXX, or install g++)")
    return cxx


def _cmake_targets(p: Path) -> dict[str, dict[str, str]]:
    """{target: {property: value}} of the imported targets that the prefix's `*Targets.cmake` files
    declare (Pinocchio's, coal's, Eigen's ...), `${_IMPORT_PREFIX}` replaced by the prefix."""
    props = {}
    for f in sorted(p.glob("lib/cmake/*/*Targets.cmake")) + sorted(p.glob("share/*/cmake/*Targets.cmake")):
        for m in re.finditer(r"^set_target_properties\((\S+) PROPERTIES\n(.*?)^\)", f.read_text(), re.M | re.S):
            props[m[1]] = {k: v.replace("${_IMPORT_PREFIX}", str(p)).replace("\\$", "$")
                           for k, v in re.findall(r'^\s*(\w+) "(.*)"$', m[2], re.M)}
    return props


def _interface(props: dict, target: str, prop: str, seen=None) -> list[str]:
    """The usage requirement `prop` (INTERFACE_COMPILE_DEFINITIONS, INTERFACE_INCLUDE_DIRECTORIES) of
    `target` and of the targets it links, CMake's `$<TARGET_PROPERTY:t,p>` resolved; targets declared
    elsewhere (Boost's) are skipped. Other generator expressions are refused rather than guessed."""
    seen = set() if seen is None else seen  # (target, property) pairs already collected
    if (target, prop) in seen or target not in props:
        return []
    seen.add((target, prop))
    out = []
    for item in filter(None, props[target].get(prop, "").split(";")):
        m = re.fullmatch(r"\$<TARGET_PROPERTY:([^,>]+),(\w+)>", item)
        if m:
            out += _interface(props, m[1], m[2], seen)
        elif "$<" in item:
            raise NativeBuildError(f"parallel_dyn.native: cannot read {prop} of {target}: "
                                   f"generator expression {item!r}")
        else:
            out.append(item)
    for dep in props[target].get("INTERFACE_LINK_LIBRARIES", "").split(";"):
        out += _interface(props, dep, prop, seen)
    return out


def build_configuration() -> dict[str, list[str]]:
    """What Pinocchio's installed CMake configuration asks of code that uses `TARGET`:
    {"defines": [...], "include_dirs": [...]}, read from the prefix's lib/cmake/pinocchio/pinocchioTargets.cmake
    (and the coal / Eigen target files it refers to)."""
    props = _cmake_targets(prefix())
    if TARGET not in props:
        raise NativeBuildError(f"parallel_dyn.native: {TARGET} is not declared in {prefix() / 'lib' / 'cmake'} "
                               f"(the pin wheel's CMake configuration)")
    dedupe = lambda xs: list(dict.fromkeys(xs))  # noqa: E731  (first occurrence wins, order kept)
    return {"defines": dedupe(_interface(props, TARGET, "INTERFACE_COMPILE_DEFINITIONS")),
            "include_dirs": dedupe(_interface(props, TARGET, "INTERFACE_INCLUDE_DIRECTORIES"))}


def compile_command(cxx: str, out: Path) -> list[str]:
    """The compiler command that builds the module into `out` with compiler `cxx`."""
    p = prefix()
    py_lib = f"boost_python{sys.version_info.major}{sys.version_info.minor}"
    cfg = build_configuration()
    system = [*cfg["include_dirs"], sysconfig.get_paths()["include"]]
    return [cxx, *FLAGS, *(f"-D{d}" for d in cfg["defines"]), *(f"-isystem{d}" for d in system),
            *map(str, SOURCES), "-o", str(out), f"-L{p / 'lib'}", "-lpinocchio_default", f"-l{py_lib}",
            f"-Wl,-rpath,{p / 'lib'}"]


def _compile(cmd: list[str], tmp: Path, objects_dir: Path | None = None) -> str:
    """Run `compile_command`'s `cmd` as one compile per source, as many at once as there are cores (each
    takes up to 2.5 minutes and 3 GB), then the link; returns the compilers' warnings. Raises
    NativeBuildError with the failing compiler's output. objects_dir: where each source's object is kept,
    named by a hash of the source, the headers and the flags, so that a rebuild after editing one source
    compiles that one only (an object appears there atomically, once complete)."""
    sources = [str(p) for p in SOURCES]
    i = cmd.index(sources[0])
    flags, link = cmd[:i], cmd[i + len(sources):]  # link: -o OUT, the libraries, the rpath
    headers = b"".join(p.read_bytes() for p in HEADERS)

    def object_for(src):
        if objects_dir is None:
            return tmp / f"{Path(src).stem}.o"
        h = hashlib.sha256(Path(src).read_bytes() + headers + " ".join(flags).encode()).hexdigest()[:20]
        return objects_dir / f"{Path(src).stem}-{h}.o"

    objects = [object_for(src) for src in sources]
    todo = [(src, obj) for src, obj in zip(sources, objects) if not obj.exists()]

    def run(c):
        return subprocess.run(c, capture_output=True, text=True)

    def compile_one(item):
        src, obj = item
        part = tmp / f"{Path(src).stem}.o.part"
        r = run([*flags, "-c", src, "-o", str(part)])
        if r.returncode == 0 and obj != part:
            obj.parent.mkdir(parents=True, exist_ok=True)
            os.replace(part, obj)
        return r

    with ThreadPoolExecutor(max_workers=max(1, min(len(todo) or 1, os.cpu_count() or 1))) as pool:
        runs = list(pool.map(compile_one, todo))
    for r in runs:
        if r.returncode != 0:
            raise NativeBuildError(f"parallel_dyn.native: compiling {SOURCE_DIR} failed:\n{r.stderr[-4000:]}")
    linked = run([*flags, *map(str, objects), *link])
    if linked.returncode != 0:
        raise NativeBuildError(f"parallel_dyn.native: linking {SOURCE_DIR} failed:\n{linked.stderr[-4000:]}")
    return "".join(r.stderr for r in runs + [linked])


@functools.lru_cache(maxsize=None)
def _key(cmd: tuple[str, ...]) -> str:
    """Hash of what the module's binary depends on: sources, compiler command, Python, and the
    versions of the wheels it is compiled and linked against (computed once per process)."""
    from importlib import metadata  # importlib.metadata: 20-30 ms at start-up (email, zipfile), only a package lookup needs it
    h = hashlib.sha256(b"".join(p.read_bytes() for p in SOURCES + HEADERS))
    sources = set(map(str, SOURCES))
    versions = []
    for dist in ("libpinocchio", "cmeel-boost", "cmeel-eigen", "coal"):
        try:
            versions.append(f"{dist}={metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            versions.append(f"{dist}=?")
    h.update(" ".join([pin.__version__, sys.version, *versions, *(c for c in cmd if c not in sources)]).encode())
    return h.hexdigest()[:16]


def build(verbose: bool = False) -> Path:
    """Compile the extension unless the cache has it; returns its path. Safe to call from several
    processes at once (a file lock; the file appears atomically). Takes about 3 minutes on 2 cores, 3 GB of RAM.
    Raises NativeBuildError (the compiler's output in the message). Compiler warnings, if any, are
    kept next to the module (`.log`) and printed with verbose."""
    cxx = _compiler()
    if not (prefix() / "include" / "eigen3" / "Eigen").is_dir():
        raise NativeBuildError("parallel_dyn.native: Eigen headers missing from the cmeel prefix "
                               "(install the `cmeel-eigen` wheel)")
    d = cache_dir()
    d.mkdir(parents=True, exist_ok=True)
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    key = _key(tuple(compile_command(cxx, Path("x"))))
    target = d / f"{MODULE}-{key}{suffix}"
    if target.exists() and damage(target) is None:
        return target
    with open(d / f".{key}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another process may be building it
        problem = damage(target) if target.exists() else None
        if target.exists() and problem is None:
            return target
        if problem is not None:
            print(f"parallel_dyn.native: {problem}; rebuilding it", file=sys.stderr)
            target.unlink()
        if verbose:
            print(f"parallel_dyn.native: compiling {', '.join(p.name for p in SOURCES)} "
                  "(once; about 3 minutes on 2 cores)", file=sys.stderr)
        with tempfile.TemporaryDirectory(dir=d) as tmp:
            out = Path(tmp) / target.name
            warnings = _compile(compile_command(cxx, out), Path(tmp), d / "objects")
            if warnings.strip():  # kept beside the module, shown when asked
                target.with_suffix(".log").write_text(warnings)
                if verbose:
                    print(warnings, file=sys.stderr)
            _record(out, target)  # the record first: a module that is visible always has one
            os.replace(out, target)
    return target


# --- verification of a cached module ------------------------------------------------------------------
def record_path(module: Path) -> Path:
    """The file beside a built module that holds its size and SHA-256 (`<size> <hex digest>`)."""
    return Path(module).with_suffix(".sha256")


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _record(built: Path, module: Path) -> None:
    """Write the record of `built` (to be moved to `module`) atomically."""
    rec = record_path(module)
    tmp = rec.with_name(rec.name + f".{os.getpid()}.tmp")
    tmp.write_text(f"{built.stat().st_size} {_digest(built)}\n")
    os.replace(tmp, rec)


def elf_problem(path: Path) -> str | None:
    """Why the file is not a complete 64/32-bit ELF image (its program segments and section headers must
    lie inside the file), or None. Catches a truncated copy, not changed bytes."""
    size = Path(path).stat().st_size
    with open(path, "rb") as f:
        head = f.read(64)
        if len(head) < 52 or head[:4] != b"\x7fELF" or head[4] not in (1, 2) or head[5] not in (1, 2):
            return "not an ELF shared library"
        bits64, end = head[4] == 2, "<" if head[5] == 1 else ">"
        if bits64:
            phoff, shoff = struct.unpack_from(end + "QQ", head, 32)
            phentsize, phnum, shentsize, shnum = struct.unpack_from(end + "HHHH", head, 54)
        else:
            phoff, shoff = struct.unpack_from(end + "II", head, 28)
            phentsize, phnum, shentsize, shnum = struct.unpack_from(end + "HHHH", head, 42)
        extent = max(phoff + phentsize * phnum, shoff + shentsize * shnum)
        if extent > size:
            return f"ELF headers end at byte {extent} of a {size}-byte file (truncated)"
        f.seek(phoff)
        table = f.read(phentsize * phnum)
        for k in range(phnum):
            if bits64:
                off, filesz = struct.unpack_from(end + "8xQ16xQ", table, k * phentsize)
            else:
                off, filesz = struct.unpack_from(end + "4xI8xI", table, k * phentsize)
            if off + filesz > size:
                return f"segment {k} ends at byte {off + filesz} of a {size}-byte file (truncated)"
    return None


def damage(module: Path) -> str | None:
    """What is wrong with a cached module file, or None when it is the one that was built: its size and
    SHA-256 against its record; a module without a record (cached by an older parallel_dyn) must be a
    complete ELF image, and is then recorded."""
    module = Path(module)
    rec = record_path(module)
    size = module.stat().st_size
    if not rec.exists():
        problem = elf_problem(module)
        if problem is not None:
            return f"cached module {module} is damaged ({problem})"
        with contextlib.suppress(OSError):  # a read-only cache: checked again next time
            _record(module, module)
        return None
    try:
        want_size, want_digest = rec.read_text().split()
        want_size = int(want_size)
    except (OSError, ValueError):
        return f"cached module {module}: unreadable record {rec.name}"
    if size != want_size:
        return f"cached module {module} is damaged ({size} bytes, {want_size} were built)"
    if _digest(module) != want_digest:
        return f"cached module {module} is damaged (its SHA-256 differs from the build's, {rec.name})"
    return None


def load(build_if_missing: bool = True, verbose: bool = True):
    """The compiled module, building it first if needed (or, with build_if_missing=False, only when it
    is already in the cache); None when unavailable, with the reason in `unavailable_reason()`. A
    failed build or import is not retried in this process."""
    global _module, _failure
    if _module is not None or _failure is not None:
        return _module
    if os.environ.get("PARALLEL_DYN_NATIVE", "1") == "0":
        _failure = "disabled by PARALLEL_DYN_NATIVE=0"
        return None
    try:
        path = build(verbose=verbose) if build_if_missing else _cached_path()
        if path is None:
            return None
        spec = importlib.util.spec_from_file_location(MODULE, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        _module, _failure = mod, None
    except (NativeBuildError, OSError, ImportError) as e:
        _failure = str(e)
    return _module


def _cached_path() -> Path | None:
    global _failure
    try:
        key = _key(tuple(compile_command(_compiler(), Path("x"))))
    except NativeBuildError as e:
        _failure = str(e)
        return None
    path = cache_dir() / f"{MODULE}-{key}{importlib.machinery.EXTENSION_SUFFIXES[0]}"
    if not path.exists():
        return None
    problem = damage(path)
    if problem is not None:  # not imported: a truncated library kills the process (SIGBUS)
        _failure = f"{problem}; `parallel-dyn build-native` rebuilds it"
        return None
    return path


def available(build_if_missing: bool = True) -> bool:
    """Whether the compiled plant step can be used (building it first when allowed)."""
    return load(build_if_missing) is not None


def unavailable_reason() -> str | None:
    """Why `load` returned None (a build error, no compiler, disabled), or None."""
    return _failure
