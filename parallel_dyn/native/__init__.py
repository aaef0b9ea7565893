"""Compiled hot-loop pieces: C++ on Pinocchio, built by CMake at `pip install` (CMakeLists.txt,
scikit-build-core) against the `pin` wheel's CMake configuration.

The simulator's hot loop calls Pinocchio once or twice per integration step; from Python each of those
calls, and the numpy arithmetic around them, costs a few microseconds of interpreter and binding
overhead, as much as the four-bar's whole dynamics. These run in C++, each the same operations as
its Python definition (which stays the reference and the fallback; tests/test_native.py compares them):

- `PlantStepper` (closed_chain_plant.cpp, the module `_closed_chain`: `CLOSED_CHAIN`, loaded only by a
  run on the closed-chain plant): one control period of the closed-chain plant (saturation, friction,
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
(parallel_dyn/simulation/engines.py). `PARALLEL_DYN_NATIVE=0` in the environment selects the Python
engine.

**Extensions: a package's own C++.** The core module holds generic parts only. A package with C++ of
its own (a case's compiled law or plant) declares its module in CMake and registers it here by its
import name:

    # mypkg/CMakeLists.txt (parallel_dyn's case packages: parallel_dyn/cases/<case>/CMakeLists.txt)
    parallel_dyn_add_extension(_mine DESTINATION mypkg SOURCES mine.cpp)
    # mypkg/__init__.py
    EXT = native.register_extension("mypkg._mine")
    mod = EXT.load()            # or None, the reason in EXT.unavailable_reason()

Its sources define `BOOST_PYTHON_MODULE(_mine)`, include the core headers by name (`#include "law.hpp"`)
and derive from the core's bound classes (`Law`, `EffortStepper`): the core module is loaded first and
boost.python's class registry is shared, so the compiled loop takes the extension's objects. A user's
package builds its module with its own scikit-build-core build: `find_package(parallel_dyn CONFIG)`
finds parallel_dyn/cmake/parallel_dynConfig.cmake (the `cmake.prefix` entry point), which defines
`parallel_dyn_add_extension` (docs/architecture.md, "C++ of a package's own").

**Checked on load.** Beside each module, CMake writes `<name>.build.json`: the Pinocchio version it was
compiled against and a hash of its sources and headers. A module compiled against another Pinocchio than
the one Python imports (the Model layout would differ), or whose sources were edited since it was built
(an editable install: `pip install -e .` again rebuilds the edited sources only), is not loaded: the
simulator says why, once, and runs in Python.
"""
from __future__ import annotations

import hashlib
import importlib
import importlib.util
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin

from ..errors import InputError

_modules: dict[str, object] = {}  # import name -> the loaded module
_failures: dict[str, str] = {}  # import name -> why it is unavailable
_said: set[str] = set()  # the modules whose unavailability was printed (once per process)


@dataclass(frozen=True)
class Extension:
    """A compiled module, by its import name (e.g. "parallel_dyn.native._native"); `CORE` is the core
    module, `CLOSED_CHAIN` the closed-chain plant's, a package's own is made by `register_extension`.
    on_demand: not loaded by `load_all` (a run that needs it loads it)."""

    module: str
    on_demand: bool = False

    @property
    def name(self) -> str:
        """The module's own name (its `BOOST_PYTHON_MODULE`)."""
        return self.module.rpartition(".")[2]

    def load(self, verbose: bool = True):
        """The loaded module, or None: see `unavailable_reason()`."""
        return load(verbose, self)

    def unavailable_reason(self) -> str | None:
        """Why `load` returned None, or None."""
        return _failures.get(self.module)


CORE = Extension(f"{__name__}._native")
CLOSED_CHAIN = Extension(f"{__name__}._closed_chain", on_demand=True)
_EXTENSIONS: dict[str, Extension] = {CLOSED_CHAIN.module: CLOSED_CHAIN}


def register_extension(module: str, on_demand: bool = False) -> Extension:
    """Register the compiled module `module` (its dotted import name, the last part starting with "_"),
    which the package's CMake build installs; returns it. Registering it again returns the same one."""
    parts = str(module).split(".")
    if len(parts) < 2 or not all(p.isidentifier() for p in parts) or not parts[-1].startswith("_") \
            or module == CORE.module:
        raise InputError(f"native.register_extension: {module!r} must be a dotted import name "
                         f"'package._module' (the module's name starting with '_'), other than the core's")
    ext = Extension(str(module), bool(on_demand))
    old = _EXTENSIONS.get(ext.module)
    if old is not None and old != ext:
        raise InputError(f"native.register_extension: {module!r} is already registered (on_demand={old.on_demand})")
    _EXTENSIONS[ext.module] = ext
    return ext


def extensions() -> tuple[Extension, ...]:
    """The registered extensions (those of the packages imported so far), in registration order."""
    return tuple(_EXTENSIONS.values())


def build_record(ext: Extension = CORE) -> dict:
    """What CMake recorded of the installed module `ext` (`<name>.build.json` beside it: "pinocchio", the
    version it was compiled against, "sources_sha256", "files"), with "path", the module's file.
    Raises ImportError when it is not installed."""
    spec = importlib.util.find_spec(ext.module)
    if spec is None or spec.origin is None:
        raise ImportError(f"{ext.module} is not installed (the build at `pip install` did not make it: "
                          f"reinstall, and read the build's output)")
    path = Path(spec.origin)
    record = path.with_name(f"{ext.name}.build.json")
    try:
        info = json.loads(record.read_text())
    except (OSError, ValueError) as e:
        raise ImportError(f"{path}: its build record {record.name} is missing or unreadable ({e}); reinstall") from None
    return {**info, "path": str(path)}


def sources_hash(package_dir: Path, files) -> str | None:
    """The hash CMake records of `files` (paths relative to package_dir), or None when one is not there
    (an installed wheel that does not ship it)."""
    listing = []
    for rel in files:
        f = Path(package_dir) / rel
        if not f.is_file():
            return None
        listing.append(f"{rel} {hashlib.sha256(f.read_bytes()).hexdigest()}\n")
    return hashlib.sha256("".join(listing).encode()).hexdigest()


def stale_reason(ext: Extension, info: dict) -> str | None:
    """Why the installed module `ext` (its `build_record`) must not be loaded, or None."""
    if info.get("pinocchio") != pin.__version__:
        return (f"{info['path']} was compiled against Pinocchio {info.get('pinocchio')}, but Python imports "
                f"Pinocchio {pin.__version__}: reinstall parallel_dyn to rebuild it")
    # the package's folders (an editable install: the checkout's, and site-packages' with the modules)
    for where in importlib.util.find_spec(ext.module.rpartition(".")[0]).submodule_search_locations:
        now = sources_hash(Path(where), info.get("files", ()))
        if now is not None and now != info.get("sources_sha256"):
            return (f"{info['path']} was built from other sources than those now in {where} (edited since "
                    f"it was installed): `pip install -e .` again rebuilds the edited ones")
    return None


def load(verbose: bool = True, ext: Extension = CORE):
    """The compiled module `ext` (default: the core one), or None when it is unavailable, with the reason
    in `unavailable_reason()` (`ext.unavailable_reason()`), printed once with verbose. An extension loads
    the core module first (its classes derive from the core's). Not retried in this process."""
    if ext.module not in _modules and ext.module not in _failures:
        failed = _try_load(ext, verbose)
        if failed is not None:
            _failures[ext.module] = failed
    failed = _failures.get(ext.module)
    # said at the first verbose call, even when a quiet one (available(), status()) found it first
    if verbose and failed is not None and ext.module not in _said and "PARALLEL_DYN_NATIVE=0" not in failed:
        _said.add(ext.module)  # never silent: the run goes on in Python, several times slower
        print(f"parallel_dyn.native: {ext.name} is unavailable, the simulation runs in Python: "
              f"{(failed.strip().splitlines() or ['(no reason given)'])[0]}", file=sys.stderr)
    return _modules.get(ext.module)


def _try_load(ext: Extension, verbose: bool) -> str | None:
    """Import `ext` into `_modules`; why it cannot be, or None."""
    if os.environ.get("PARALLEL_DYN_NATIVE", "1") == "0":
        return "disabled by PARALLEL_DYN_NATIVE=0"
    if ext is not CORE and load(verbose) is None:
        return f"the core module is unavailable: {_failures[CORE.module]}"
    try:
        failed = stale_reason(ext, build_record(ext))
        if failed is None:
            _modules[ext.module] = importlib.import_module(ext.module)
        return failed
    except ImportError as e:  # not installed, or an unresolved symbol (another Pinocchio's ABI)
        return str(e)


def load_all(verbose: bool = True, also=()) -> None:
    """Load the core module and every registered extension but the on-demand ones (those in `also` too)
    at a job's start, so each unavailable one is reported there, not in the middle of a run."""
    for ext in (CORE, *(e for e in extensions() if not e.on_demand or e in also)):
        load(verbose, ext)


def available() -> bool:
    """Whether the core compiled module can be used."""
    return load(verbose=False) is not None


def unavailable_reason() -> str | None:
    """Why the core module is unavailable (not installed, stale, disabled), or None."""
    return _failures.get(CORE.module)


def status() -> list[dict]:
    """One row per compiled module (the core, the closed chain's, the registered extensions'): "module",
    "loaded", "path", "pinocchio" (compiled against), "reason" (why it is unavailable)."""
    rows = []
    for ext in (CORE, *extensions()):
        mod = load(False, ext)
        try:
            info = build_record(ext)
        except ImportError:
            info = {}
        rows.append({"module": ext.module, "loaded": mod is not None, "path": info.get("path"),
                     "pinocchio": info.get("pinocchio"), "reason": ext.unavailable_reason()})
    return rows
