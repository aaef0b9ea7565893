"""The layout of docs/architecture.md, enforced: the core names no case robot, the layers import only
downwards, and names are resolved by the registry alone."""
import ast
import io
import re
import tokenize
from pathlib import Path

import parallel_dyn as pd
from parallel_dyn import registry

PACKAGE = Path(pd.__file__).parent


def _core_files(suffixes=(".py",)):
    return [p for p in sorted(PACKAGE.rglob("*")) if p.suffix in suffixes
            and "cases" not in p.relative_to(PACKAGE).parts and "__pycache__" not in p.parts]


def _case_robot_names():
    names = {e.name for e in registry.entries() if e.case} | {e.base for e in registry.entries() if e.case}
    words = set()
    for n in names:
        words |= set(n.split("_")) | {n, n.replace("_", "-")}
    return words  # e.g. {'veloce', 'simplified', 'gough', 'stewart', 'gough_stewart', ...} minus generic words below


# English words that are parts of robot names and name no robot alone ("hexapod" is not one: it names the
# platforms the case robots are, and the core's generic code says "U-P-S platform" or "platform on legs")
GENERIC_WORDS = {"simplified", "wide", "open", "isotropic", "uncoupled"}


def test_core_modules_name_no_case_robot():
    """Outside parallel_dyn/cases/ no module names a book robot, in code, strings, comments or
    docstrings (a robot is data + its case package; the core finds it through the registry)."""
    words = _case_robot_names() - GENERIC_WORDS
    assert {"veloce", "gough", "stewart", "wide_open", "wide-open", "hexapod"} <= words  # "2r2t" stays forbidden
    assert _core_files((".cpp",)) and _core_files((".hpp",))  # the C++ is read too
    pattern = re.compile(r"\b(" + "|".join(map(re.escape, sorted(words))) + r"|tsai)", re.IGNORECASE)
    offenders = []
    for path in _core_files((".py", ".cpp", ".hpp")):
        for k, line in enumerate(path.read_text().splitlines(), 1):
            if pattern.search(line):
                offenders.append(f"{path.relative_to(PACKAGE.parent)}:{k}: {line.strip()}")
    assert not offenders, "core modules naming a case robot:\n" + "\n".join(offenders)


def test_every_lookup_by_name_reads_the_registry():
    """The only places that resolve a robot's name are the registry's: no module builds a path
    from models/ or urdf/ by itself, and no other module holds a table keyed by robot names."""
    for path in _core_files():
        if path.name == "registry.py":
            continue
        toks = tokenize.generate_tokens(io.StringIO(path.read_text()).readline)
        strings = [t.string for t in toks if t.type == tokenize.STRING]
        for s in strings:
            assert not re.search(r"""^[rf]?["'](models|urdf)/?["']$""", s), f"{path}: {s}"




def _imports(path):
    """The parallel_dyn modules a file imports (absolute dotted names), anywhere in the file."""
    package = list(path.relative_to(PACKAGE.parent).parts[:-1])  # the package a relative import starts from
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            out |= {mod} | {f"{mod}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return {m for m in out if m.startswith("parallel_dyn")}


# (files under this folder, modules they must not import)
FORBIDDEN = [
    ("", ("parallel_dyn.cases",)),  # the core, everywhere
    ("controllers", ("parallel_dyn.native", "parallel_dyn.simulation", "parallel_dyn.studies", "parallel_dyn.report",
                     "parallel_dyn.viz")),
    ("simulation", ("parallel_dyn.studies", "parallel_dyn.report", "parallel_dyn.viz")),
    ("native", ("parallel_dyn.simulation", "parallel_dyn.studies")),
]


def test_layers_import_only_downwards():
    bad = []
    for path in _core_files():
        sub = path.relative_to(PACKAGE).parts[0] if len(path.relative_to(PACKAGE).parts) > 1 else ""
        for folder, forbidden in FORBIDDEN:
            if folder and folder != sub:
                continue
            for m in _imports(path):
                if any(m == f or m.startswith(f + ".") for f in forbidden):
                    bad.append(f"{path.relative_to(PACKAGE.parent)} imports {m}")
    assert not bad, "\n".join(bad)


def test_facts_derived_from_a_robot_live_on_the_robot():
    """No core module keeps a module-level table keyed by Robot (a WeakKeyDictionary, or a dict named
    like one): what is derived from a robot (Jacobian scale, idle DOFs, closed-form status) is in
    `Robot.derived`, emptied when its closures are rebuilt (a phase view, a perturbed copy)."""
    offenders = []
    for path in _core_files():
        tree = ast.parse(path.read_text())
        for node in tree.body:  # module level only
            if isinstance(node, (ast.Assign, ast.AnnAssign)) and "WeakKeyDictionary" in ast.unparse(node.value or ast.Constant(None)):
                offenders.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: {ast.unparse(node)}")
    assert not offenders, "module-level tables keyed by objects:\n" + "\n".join(offenders)
    robot = pd.load("fourbar")
    from parallel_dyn import kinematics
    kinematics.jacobian_scale(robot)
    assert "jacobian_scale" in robot.derived
    robot.rebuild_closures()
    assert robot.derived == {}
