"""Compiled hot-loop pieces, built on first use against the installed `pin` wheel.

The simulator's hot loop calls Pinocchio once or twice per integration step; from Python each of those
calls, and the numpy arithmetic around them, costs a few microseconds of interpreter and binding
overhead, as much as the four-bar's whole dynamics. These run in C++, each the same operations as
its Python definition (which stays the reference and the fallback; tests/test_native.py compares them):

- `PlantStepper` (simulation_loop.cpp): one control period of the plant (saturation, friction,
  `constraintDynamics`, semi-implicit Euler, every substep) in one call;
- `ClosedLoop` (simulation_loop.cpp): the whole control loop (sensors, law, plant, logs) over a
  segment of periods, for a law that has a C++ form;
- `PDLaw`, `L1Law` (laws.cpp): the PD and L1 / extended L1 laws, on the controllers' own arrays.

`simulation.simulate` uses them with `SimulationOptions.engine` "auto" (the default) or "native".

It is compiled, once per source / Pinocchio / Python version, with the machine's C++ compiler against
the headers and libraries that the `pin`, `cmeel-boost` and `cmeel-eigen` wheels install, so it always
matches the Pinocchio that Python imports. The result is cached in `$PARALLEL_DYN_CACHE` (default
`~/.cache/parallel_dyn`); `parallel-dyn build-native` builds it ahead of time. When it cannot be built
(no compiler, say), `available()` is False with the reason in `unavailable_reason()`, and the simulator
and the controllers fall back to Python. `PARALLEL_DYN_NATIVE=0` in the environment turns it off.
"""
from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

import pinocchio as pin

from ..errors import InputError

SOURCES = [Path(__file__).with_name(f) for f in ("module.cpp", "simulation_loop.cpp", "laws.cpp")]
HEADERS = [Path(__file__).with_name(f) for f in ("buffers.hpp", "law.hpp")]
SOURCE_DIR = Path(__file__).parent
MODULE = "_native"
# Pinocchio's exported compile definitions (its CMake config); the Model/Data layout depends on them.
# No -march: Eigen's alignment must stay that of the wheel (16 bytes), or the Model we are handed
# would be read with the wrong layout.
DEFINES = ["PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", "PINOCCHIO_WITH_COLLISION", "BOOST_MPL_LIMIT_LIST_SIZE=30",
           "BOOST_MPL_LIMIT_VECTOR_SIZE=30", "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
           "BOOST_FUSION_INVOKE_MAX_ARITY=12", "NDEBUG"]
FLAGS = ["-O3", "-std=c++17", "-shared", "-fPIC", "-w"]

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
    raise InputError("parallel_dyn.native: no cmeel.prefix/include/pinocchio on sys.path "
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
        raise InputError("parallel_dyn.native: no C++ compiler (set CXX, or install g++)")
    return cxx


def _command(cxx: str, out: Path) -> list[str]:
    p = prefix()
    py_lib = f"boost_python{sys.version_info.major}{sys.version_info.minor}"
    return [cxx, *FLAGS, *(f"-D{d}" for d in DEFINES),
            f"-I{p / 'include'}", f"-I{p / 'include' / 'eigen3'}", f"-I{sysconfig.get_paths()['include']}",
            *map(str, SOURCES), "-o", str(out), f"-L{p / 'lib'}", "-lpinocchio_default", f"-l{py_lib}",
            f"-Wl,-rpath,{p / 'lib'}"]


@functools.lru_cache(maxsize=None)
def _key(cmd: tuple[str, ...]) -> str:
    """Hash of what the module's binary depends on: sources, compiler command, Python, and the
    versions of the wheels it is compiled and linked against (computed once per process)."""
    from importlib import metadata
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
    processes at once (a file lock; the file appears atomically). Takes about a minute, 3 GB of RAM."""
    cxx = _compiler()
    if not (prefix() / "include" / "eigen3" / "Eigen").is_dir():
        raise InputError("parallel_dyn.native: Eigen headers missing from the cmeel prefix "
                         "(install the `cmeel-eigen` wheel)")
    d = cache_dir()
    d.mkdir(parents=True, exist_ok=True)
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    key = _key(tuple(_command(cxx, Path("x"))))
    target = d / f"{MODULE}-{key}{suffix}"
    if target.exists():
        return target
    import fcntl  # (POSIX; the pin wheels this builds against are Linux/macOS)
    with open(d / f".{key}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another process may be building it
        if target.exists():
            return target
        if verbose:
            print(f"parallel_dyn.native: compiling {', '.join(p.name for p in SOURCES)} (once; about a minute)",
                  file=sys.stderr)
        with tempfile.TemporaryDirectory(dir=d) as tmp:
            out = Path(tmp) / target.name
            r = subprocess.run(_command(cxx, out), capture_output=True, text=True)
            if r.returncode != 0:
                raise InputError(f"parallel_dyn.native: compiling {SOURCE_DIR} failed:\n{r.stderr[-4000:]}")
            os.replace(out, target)
    return target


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
    except (InputError, OSError, ImportError) as e:
        _failure = str(e)
    return _module


def _cached_path() -> Path | None:
    try:
        key = _key(tuple(_command(_compiler(), Path("x"))))
    except InputError as e:
        global _failure
        _failure = str(e)
        return None
    path = cache_dir() / f"{MODULE}-{key}{importlib.machinery.EXTENSION_SUFFIXES[0]}"
    return path if path.exists() else None


def available(build_if_missing: bool = True) -> bool:
    """Whether the compiled plant step can be used (building it first when allowed)."""
    return load(build_if_missing) is not None


def unavailable_reason() -> str | None:
    return _failure
