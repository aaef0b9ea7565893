"""Compiled hot-loop pieces, built on first use against the installed `pin` wheel.

The simulator's hot loop calls Pinocchio once or twice per integration step; from Python each of those
calls, and the numpy arithmetic around them, costs a few microseconds of interpreter and binding
overhead, as much as the four-bar's whole dynamics. These run in C++, each the same operations as
its Python definition (which stays the reference and the fallback; tests/test_native.py compares them):

- `PlantStepper` (closed_chain_plant.cpp, the module `_closed_chain` built on first use: `CLOSED_CHAIN`):
  one control period of the closed-chain plant (saturation, friction,
  `constraintDynamics`, semi-implicit Euler, every substep) in one call;
- `ClosedLoop` (simulation_loop.cpp): the whole control loop (sensors, law, plant, logs) over a
  segment of periods, for a law that has a C++ form;
- `GenericPlant` (generic_plant.cpp): any tree with holonomic closures in reduced coordinates (the
  independent velocities by a pivoted Gram-Schmidt on the closure Jacobian, the dependent joints by
  Newton, Kane's sums); `TranslatingPlant`, `UpsPlant` (translating_plant.cpp, ups_plant.cpp on
  reduced_plant.hpp): faster closed forms of the same for Delta-type robots and U-P-S platforms
  (simulation/plants registers the families, one module each, which read what a model fits; their definition is
  constraintDynamics, tests/test_generic_plant.py and test_reduced_plant.py compare them);
- `PDLaw`, `L1Law` (laws.cpp): the PD and L1 / extended L1 laws, on the controllers' own arrays
  (laws.py is the registry of compiled laws: controller class, model class, module, constructor);
- typed layouts (`Closure`, `TranslatingLayout`, `UpsLayout` and their parts): what each plant family
  reads of a model, as bound structs.

`simulation.simulate` uses them with `SimulationOptions.engine` "auto" (the default) or "native"
(parallel_dyn/simulation/engines.py).

**Extensions: a package's own C++.** The core module holds generic parts only. A package with C++ of
its own (a case's compiled law or plant) registers it as a separate extension module, built by the
same machinery into the same cache:

    EXT = native.register_extension("_mine", [Path(__file__).with_name("mine.cpp"), native.source("joint_inertia.cpp")])
    mod = EXT.load()            # built on first use (or None, the reason in EXT.unavailable_reason())

Its sources define `BOOST_PYTHON_MODULE(_mine)`, include the core headers by name (`#include "law.hpp"`)
and derive from the core's bound classes (`Law`, `EffortStepper`): the core module is loaded first and
boost.python's class registry is shared, so the compiled loop takes the extension's objects. Nothing
depends on the order in which Python modules are imported: an extension is built and loaded when the
code that registered it asks for it (`EXT.load()`, e.g. when the engine builds its law), the case
package registers it when imported (its `__init__`, so a controller on its model finds its law), and
`parallel-dyn build-native` builds the core and every extension the registered robots' case packages
register (docs/architecture.md, "C++ of a package's own").
Each extension's cache key hashes its sources, its headers and the core headers, so an edited source
never loads a stale module.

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
import signal
import socket
import struct
import subprocess
import sys
import sysconfig
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin

from ..errors import InputError, NativeBuildError

SOURCE_DIR = Path(__file__).parent
# The longest to compile first (generic_plant.cpp: 40 s), so the others fill the second core beside it.
SOURCES = [SOURCE_DIR / f for f in ("generic_plant.cpp", "module.cpp", "simulation_loop.cpp", "laws.cpp",
                                    "translating_plant.cpp", "ups_plant.cpp", "joint_inertia.cpp")]
HEADERS = [SOURCE_DIR / f for f in ("buffers.hpp", "law.hpp", "stepper.hpp", "reduced_plant.hpp", "joint_inertia.hpp")]
MODULE = "_native"
TARGET = "pinocchio::pinocchio_default"  # the CMake target of the library the module links
# Our own flags. The compile definitions and include directories come from Pinocchio's installed CMake
# configuration (`build_configuration`): the Model/Data layout depends on them. No -march: Eigen's
# alignment must stay that of the wheel (16 bytes), or the Model we are handed would be read with the
# wrong layout. Warnings are on for our sources; third-party headers come in as -isystem (silent).
FLAGS = ["-O3", "-std=c++17", "-shared", "-fPIC", "-DNDEBUG", "-Wall", "-Wextra", f"-iquote{SOURCE_DIR}"]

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


@dataclass(frozen=True)
class Extension:
    """A compiled module: its Python name (`BOOST_PYTHON_MODULE(name)` in one of its sources), its sources
    and the headers they include besides the core's (`HEADERS`, always part of its key). `CORE` is the
    core module; a package's own is made by `register_extension`."""

    name: str
    sources: tuple
    headers: tuple = ()
    on_demand: bool = False  # built when first asked for, not by load_all (build_all builds it)

    def load(self, build_if_missing: bool = True, verbose: bool = True):
        """The loaded module (built first if needed and allowed), or None: see `unavailable_reason()`."""
        return load(build_if_missing, verbose, self)

    def build(self, verbose: bool = False) -> Path:
        """Compile it unless the cache has it; its path (see `build`)."""
        return build(verbose, self)

    def unavailable_reason(self) -> str | None:
        """Why `load` returned None, or None."""
        return _failure if self is CORE else _ext_failures.get(self.name)


CORE = Extension(MODULE, tuple(SOURCES), ())
# The closed-chain plant step (plant="closed-chain", the opt-in reference plant): a module of its own,
# built when a run first asks for it, so that a job on the default (reduced) plants never compiles
# it, about a CPU minute (constraintDynamics itself comes from libpinocchio_default).
CLOSED_CHAIN = Extension("_closed_chain", (SOURCE_DIR / "closed_chain_plant.cpp",),
                         (SOURCE_DIR / "constraint_dynamics_decl.hpp",), on_demand=True)
_EXTENSIONS: dict[str, Extension] = {CLOSED_CHAIN.name: CLOSED_CHAIN}
_ext_modules: dict[str, object] = {}  # name -> the loaded extension module
_ext_failures: dict[str, str] = {}  # name -> why it is unavailable


def source(name: str) -> Path:
    """A core source file an extension compiles too (e.g. "joint_inertia.cpp"): one module's symbols are
    not visible to another's."""
    path = SOURCE_DIR / name
    if not path.is_file():
        raise InputError(f"parallel_dyn.native.source: no core source {name!r} in {SOURCE_DIR}")
    return path


def register_extension(name: str, sources, headers=(), on_demand: bool = False) -> Extension:
    """Register the extension module `name` (a Python identifier starting with "_", not the core's) built
    from `sources` (paths; one defines BOOST_PYTHON_MODULE(name)) with `headers` in its key; returns it.
    on_demand: built only when first asked for (`load`), not by `load_all`. Registering the same name
    again with the same files returns the same extension."""
    ext = Extension(str(name), tuple(Path(x) for x in sources), tuple(Path(x) for x in headers), bool(on_demand))
    if not (ext.name.startswith("_") and ext.name.isidentifier()) or ext.name == MODULE:
        raise InputError(f"native.register_extension: name {name!r} must be an identifier starting with '_' "
                         f"other than {MODULE!r}")
    missing = [str(f) for f in ext.sources + ext.headers if not f.is_file()]
    if not ext.sources or missing:
        raise InputError(f"native.register_extension({name!r}): missing source or header files {missing or '(none given)'}")
    old = _EXTENSIONS.get(ext.name)
    if old is not None and old != ext:
        raise InputError(f"native.register_extension: {name!r} is already registered with other files "
                         f"({', '.join(str(f) for f in old.sources)})")
    _EXTENSIONS[ext.name] = ext
    return ext


def extensions() -> tuple[Extension, ...]:
    """The registered extensions (those of the packages imported so far), in registration order."""
    return tuple(_EXTENSIONS.values())


def compile_command(cxx: str, out: Path, ext: Extension = CORE) -> list[str]:
    """The compiler command that builds `ext` (default the core module) into `out` with compiler `cxx`."""
    p = prefix()
    py_lib = f"boost_python{sys.version_info.major}{sys.version_info.minor}"
    cfg = build_configuration()
    system = [*cfg["include_dirs"], sysconfig.get_paths()["include"]]
    return [cxx, *FLAGS, *(f"-D{d}" for d in cfg["defines"]), *(f"-isystem{d}" for d in system),
            *map(str, ext.sources), "-o", str(out), f"-L{p / 'lib'}", "-lpinocchio_default", f"-l{py_lib}",
            f"-Wl,-rpath,{p / 'lib'}"]


_COMPILE_SLOTS = threading.BoundedSemaphore(os.cpu_count() or 1)  # compilers running in this process
_COMPILERS: set = set()  # the compiler processes running now (killed when the build is interrupted)
_INTERRUPTED = threading.Event()  # set by an interrupt: the build's other threads start no compiler


def _run_compiler(cmd) -> subprocess.CompletedProcess:
    if _INTERRUPTED.is_set():
        raise NativeBuildError("parallel_dyn.native: the build was interrupted")
    # a session of its own: the driver's cc1plus dies with it (killpg), and a terminal's Ctrl-C reaches us
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    _COMPILERS.add(p)
    try:
        out, err = p.communicate()
    finally:
        _COMPILERS.discard(p)
    return subprocess.CompletedProcess(cmd, p.returncode, out, err)


@contextlib.contextmanager
def _compilers_killed_on_interrupt():
    """Around a wait for compiler threads: Ctrl-C (or any error) there kills the running compilers, so the
    threads return at once instead of after minutes of compiling."""
    if not _COMPILERS:
        _INTERRUPTED.clear()  # a new build after an interrupted one
    try:
        yield
    except BaseException:
        _INTERRUPTED.set()
        for p in list(_COMPILERS):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGKILL)
        raise


def _compile(cmd: list[str], tmp: Path, objects_dir: Path | None = None, ext: Extension = CORE) -> str:
    """Run `compile_command`'s `cmd` as one compile per source, as many at once as there are cores (each
    takes up to 2.5 minutes and 3 GB), then the link; returns the compilers' warnings. Raises
    NativeBuildError with the failing compiler's output. objects_dir: where each source's object is kept,
    named by a hash of the source, the headers and the flags, so that a rebuild after editing one source
    compiles that one only (an object appears there atomically, once complete)."""
    sources = [str(p) for p in ext.sources]
    i = cmd.index(sources[0])
    flags, link = cmd[:i], cmd[i + len(sources):]  # link: -o OUT, the libraries, the rpath
    headers = b"".join(p.read_bytes() for p in HEADERS + list(ext.headers))

    def object_for(src):
        if objects_dir is None:
            return tmp / f"{Path(src).stem}.o"
        h = hashlib.sha256(Path(src).read_bytes() + headers + " ".join(flags).encode()).hexdigest()[:20]
        return objects_dir / f"{Path(src).stem}-{h}.o"

    objects = [object_for(src) for src in sources]
    todo = [(src, obj) for src, obj in zip(sources, objects) if not obj.exists()]

    run = _run_compiler

    def compile_one(item):
        src, obj = item
        part = tmp / f"{Path(src).stem}.o.part"
        with _COMPILE_SLOTS:  # with build_all's extensions side by side: no more compilers than cores
            r = run([*flags, "-c", src, "-o", str(part)])
        if r.returncode == 0 and obj != part:
            obj.parent.mkdir(parents=True, exist_ok=True)
            os.replace(part, obj)
        return r

    with ThreadPoolExecutor(max_workers=max(1, min(len(todo) or 1, os.cpu_count() or 1))) as pool, \
            _compilers_killed_on_interrupt():
        runs = list(pool.map(compile_one, todo))
    where = Path(sources[0]).parent
    for r in runs:
        if r.returncode != 0:
            raise NativeBuildError(f"parallel_dyn.native: compiling {where} ({ext.name}) failed:\n{r.stderr[-4000:]}")
    linked = run([*flags, *map(str, objects), *link])
    if linked.returncode != 0:
        raise NativeBuildError(f"parallel_dyn.native: linking {where} ({ext.name}) failed:\n{linked.stderr[-4000:]}")
    return "".join(r.stderr for r in runs + [linked])


@functools.lru_cache(maxsize=None)
def _key(cmd: tuple[str, ...], ext: Extension = CORE) -> str:
    """Hash of what `ext`'s binary depends on: its sources and headers, the core headers, the compiler
    command, Python, and the versions of the wheels it is compiled and linked against (computed once per
    process)."""
    from importlib import metadata  # importlib.metadata: 20-30 ms at start-up (email, zipfile), only a package lookup needs it
    files = list(ext.sources) + HEADERS + list(ext.headers)
    h = hashlib.sha256(b"".join(p.read_bytes() for p in files))
    sources = set(map(str, ext.sources))
    versions = []
    for dist in ("libpinocchio", "cmeel-boost", "cmeel-eigen", "coal"):
        try:
            versions.append(f"{dist}={metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            versions.append(f"{dist}=?")
    h.update(" ".join([pin.__version__, sys.version, *versions, *(c for c in cmd if c not in sources)]).encode())
    return h.hexdigest()[:16]


def _target(ext: Extension, cxx: str) -> Path:
    """The cache path of `ext`'s module built with `cxx`."""
    key = _key(tuple(compile_command(cxx, Path("x"), ext)), ext)
    return cache_dir() / f"{ext.name}-{key}{importlib.machinery.EXTENSION_SUFFIXES[0]}"


def build(verbose: bool = False, ext: Extension = CORE) -> Path:
    """Compile the extension `ext` (default: the core module) unless the cache has it; returns its path.
    Safe to call from several processes at once (a file lock; the file appears atomically). The core
    takes about 3 minutes on 2 cores, 3 GB of RAM. Raises NativeBuildError (the compiler's output in the
    message). Compiler warnings, if any, are kept next to the module (`.log`) and printed with verbose."""
    cxx = _compiler()
    if not (prefix() / "include" / "eigen3" / "Eigen").is_dir():
        raise NativeBuildError("parallel_dyn.native: Eigen headers missing from the cmeel prefix "
                               "(install the `cmeel-eigen` wheel)")
    d = cache_dir()
    d.mkdir(parents=True, exist_ok=True)
    target = _target(ext, cxx)
    if target.exists() and damage(target) is None:
        return target
    with open(d / f".{target.stem}.lock", "a+") as lock:  # "a+": the holder's line stays readable
        _wait_for_lock(lock, ext, verbose)  # another process may be building it
        problem = damage(target) if target.exists() else None
        if target.exists() and problem is None:
            return target
        if problem is not None:
            print(f"parallel_dyn.native: {problem}; rebuilding it", file=sys.stderr)
            target.unlink()
        if verbose:
            print(f"parallel_dyn.native: compiling {', '.join(p.name for p in ext.sources)} into {ext.name} "
                  "(once per version of them)", file=sys.stderr)
        with tempfile.TemporaryDirectory(dir=d) as tmp:
            out = Path(tmp) / target.name
            warnings = _compile(compile_command(cxx, out, ext), Path(tmp), d / "objects", ext)
            if warnings.strip():  # kept beside the module, shown when asked
                target.with_suffix(".log").write_text(warnings)
                if verbose:
                    print(warnings, file=sys.stderr)
            _record(out, target)  # the record first: a module that is visible always has one
            os.replace(out, target)
    return target


WAIT_REPORT = 30.0  # [s] how often a process waiting for another's build says it still waits


def _wait_for_lock(lock, ext: Extension, verbose: bool) -> None:
    """Take the build lock of `ext`; while another process holds it, say who (its line in the lock file) and,
    every WAIT_REPORT seconds, how long it has waited. Then write this process's line."""
    t0, said = time.monotonic(), 0.0
    while True:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            break
        except BlockingIOError:
            waited = time.monotonic() - t0
            if verbose and (said == 0.0 or waited - said >= WAIT_REPORT):
                lock.seek(0)
                holder = lock.read().strip() or "another process"
                print(f"parallel_dyn.native: waiting for {holder}, which is building {ext.name} "
                      f"({waited:.0f} s so far; a build takes about 3 minutes)", file=sys.stderr, flush=True)
                said = max(waited, 1e-9)
            time.sleep(0.5)
    lock.seek(0)
    lock.truncate()
    lock.write(f"pid {os.getpid()} on {socket.gethostname()} since {time.strftime('%H:%M:%S')}\n")
    lock.flush()


def build_all(verbose: bool = False, exts=None) -> list[Path]:
    """Build the core module and every registered extension (or the Extensions `exts`), side by side
    (each has its own lock and objects; only loading needs the core first); their paths."""
    exts = (CORE, *extensions()) if exts is None else tuple(exts)
    with ThreadPoolExecutor(max_workers=len(exts)) as pool, _compilers_killed_on_interrupt():
        return list(pool.map(lambda e: build(verbose, e), exts))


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


def load(build_if_missing: bool = True, verbose: bool = True, ext: Extension = CORE):
    """The compiled module `ext` (default: the core one), building it first if needed (or, with
    build_if_missing=False, only when it is already in the cache); None when unavailable, with the reason
    in `unavailable_reason()` (`ext.unavailable_reason()`). An extension loads the core module first (its
    classes derive from the core's). A failed build or import is not retried in this process."""
    global _module, _failure
    core = ext is CORE
    done = _module if core else _ext_modules.get(ext.name)
    failed = _failure if core else _ext_failures.get(ext.name)
    if done is not None or failed is not None:
        return done
    if os.environ.get("PARALLEL_DYN_NATIVE", "1") == "0":
        failed = "disabled by PARALLEL_DYN_NATIVE=0"
    elif not core and load(build_if_missing, verbose) is None:
        failed = f"the core module is unavailable: {_failure}"
    else:
        try:
            path = build(verbose=verbose, ext=ext) if build_if_missing else _cached_path(ext)
            if path is None:
                return None
            spec = importlib.util.spec_from_file_location(ext.name, path)
            done = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(done)
        except (NativeBuildError, OSError, ImportError) as e:
            done, failed = None, str(e)
            if verbose:  # never silent: the run goes on in Python, several times slower
                print(f"parallel_dyn.native: {ext.name} is unavailable, the simulation falls back to Python: "
                      f"{(failed.strip().splitlines() or ['(no reason given)'])[0]}", file=sys.stderr)
    if core:
        _module, _failure = done, failed
    elif done is not None:
        _ext_modules[ext.name] = done
    else:
        _ext_failures[ext.name] = failed
    return done


def _cached_path(ext: Extension = CORE) -> Path | None:
    try:
        path = _target(ext, _compiler())
    except NativeBuildError as e:
        _set_failure(ext, str(e))
        return None
    if not path.exists():
        return None
    problem = damage(path)
    if problem is not None:  # not imported: a truncated library kills the process (SIGBUS)
        _set_failure(ext, f"{problem}; `parallel-dyn build-native` rebuilds it")
        return None
    return path


def _set_failure(ext: Extension, why: str) -> None:
    global _failure
    if ext is CORE:
        _failure = why
    else:
        _ext_failures[ext.name] = why


def load_all(verbose: bool = True, also=()) -> None:
    """Build, side by side, and load the core module and every registered extension but the on-demand
    ones (those in `also` too), so that no job compiles one in its middle, after the other (a job's
    first step; a failure is recorded as `load` records it, and the simulator then falls back to Python)."""
    exts = [CORE, *(e for e in extensions() if not e.on_demand or e in also)]
    if os.environ.get("PARALLEL_DYN_NATIVE", "1") != "0":
        with contextlib.suppress(NativeBuildError, OSError):
            build_all(verbose, exts)
    for ext in exts:
        load(verbose=verbose, ext=ext)


def available(build_if_missing: bool = True) -> bool:
    """Whether the compiled plant step can be used (building it first when allowed)."""
    return load(build_if_missing) is not None


def unavailable_reason() -> str | None:
    """Why `load` returned None (a build error, no compiler, disabled), or None."""
    return _failure
