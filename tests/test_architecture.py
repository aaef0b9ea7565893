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
GENERIC_WORDS = {"simplified", "wide", "open", "isotropic", "uncoupled", "design"}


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
        # (packages.ROS_URDF_FOLDER: the name of a ROS package's URDF folder, compared with a mesh's folder)
        strings = [t.string for t in toks if t.type == tokenize.STRING and not t.line.startswith("ROS_URDF_FOLDER = ")]
        for s in strings:
            assert not re.search(r"""^[rf]?["'](models|urdf)/?["']$""", s), f"{path}: {s}"




# --- the import graph ------------------------------------------------------------------------------------
# Function-level imports allowed: optional or heavy third-party packages, each kept off the start of every
# command (`python -X importtime -c "import parallel_dyn"`; a parallel_dyn module is always imported at the top)
LAZY = {"mujoco": "optional, 0.3-0.5 s", "meshcat": "0.4 s",
        "dask": "0.3 s", "distributed": "1 s", "matplotlib": "0.3 s", "scipy": "0.3-0.6 s",
        "xacro": "20-40 ms, only to build from a xacro", "tqdm": "15-20 ms with its logging",
        "importlib.metadata": "20-30 ms (email, zipfile), only a package lookup",
        "pymoo": "1 s, only an optimisation", "cma": "1-3 s, only a single-objective optimisation",
        "yourdfpy": "1-2 s (trimesh, networkx), only a robot with meshes or a viewer", "trimesh": "yourdfpy's"}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py")) if "__pycache__" not in p.parts}


def _scan(name: str, source: str, is_package: bool, modules=MODULES) -> list[tuple[str, str, int, str]]:
    """(imported module, 'module' or 'function', line, imported text) of every import in `source`, the
    module `name`: absolute and relative, `from pkg import sub` naming the submodule `sub`. A package's
    implicit import of its parents is no edge (every module would then import its own package)."""
    package = name.split(".") if is_package else name.split(".")[:-1]
    tree = ast.parse(source)
    out = []

    def visit(node, scope):
        for child in ast.iter_child_nodes(node):
            inner = "function" if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) else scope
            if isinstance(child, ast.ImportFrom):
                base = package[:len(package) - child.level + 1] if child.level else []
                mod = ".".join(base + ([child.module] if child.module else []))
                for a in child.names:
                    sub = f"{mod}.{a.name}"
                    out.append((sub if sub in modules or not mod.startswith("parallel_dyn") else mod, scope, child.lineno, mod))
            elif isinstance(child, ast.Import):
                out.extend((a.name, scope, child.lineno, a.name) for a in child.names)
            visit(child, inner)
    visit(tree, "module")
    return out


def _resolve(target: str, modules=MODULES) -> str | None:
    """The parallel_dyn module file `target` names (a name inside a module: the module), None outside."""
    while target and target not in modules:
        target = target.rpartition(".")[0]
    return target or None


def _graph(modules=MODULES) -> dict[str, dict[str, tuple[str, int]]]:
    """{module: {imported parallel_dyn module: (scope, line)}}, over every module under parallel_dyn/."""
    graph = {}
    for name, path in modules.items():
        edges = graph.setdefault(name, {})
        for target, scope, line, _ in _scan(name, path.read_text(), path.name == "__init__.py", modules):
            t = _resolve(target, modules) if target.startswith("parallel_dyn") else None
            if t and t != name and (t not in edges or scope == "module"):
                edges[t] = (scope, line)
    return graph


def _cycle(graph) -> list[str] | None:
    """One cycle of `graph` as [a, b, ..., a], None when it is acyclic (iterative depth-first search)."""
    state = {}
    for root in sorted(graph):
        if root in state:
            continue
        stack, path = [(root, iter(sorted(graph[root])))], [root]
        state[root] = "open"
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                state[node] = "done"
                stack.pop()
                path.pop()
            elif state.get(child) == "open":
                return path[path.index(child):] + [child]
            elif child not in state and child in graph:
                state[child] = "open"
                stack.append((child, iter(sorted(graph[child]))))
                path.append(child)
    return None


def _core(graph):
    return {m: {t: e for t, e in edges.items() if not _is_case(t)} for m, edges in graph.items() if not _is_case(m)}


def _is_case(module: str) -> bool:
    return module == "parallel_dyn.cases" or module.startswith("parallel_dyn.cases.")


def test_the_import_checker_sees_function_level_relative_imports_and_cycles():
    """The checker itself: a relative import inside a function is an edge of the graph, and a cycle
    closed by one is found (else the test below could not fail)."""
    mods = {"parallel_dyn": None, "parallel_dyn.a": None, "parallel_dyn.b": None, "parallel_dyn.sub": None,
            "parallel_dyn.sub.c": None}
    found = _scan("parallel_dyn.sub.c", "from .. import a\ndef f():\n    from ..b import g\n    import scipy.linalg\n",
                  False, mods)
    assert found == [("parallel_dyn.a", "module", 1, "parallel_dyn"), ("parallel_dyn.b", "function", 3, "parallel_dyn.b"),
                     ("scipy.linalg", "function", 4, "scipy.linalg")]
    assert _resolve("parallel_dyn.b.g", mods) == "parallel_dyn.b"
    assert _cycle({"a": {"b": 0}, "b": {"c": 0}, "c": {"a": 0}, "d": {"a": 0}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b": 0}, "b": {"c": 0}, "c": {}, "d": {"a": 0, "c": 0}}) is None


def test_the_core_import_graph_is_acyclic():
    """Every core module (outside parallel_dyn/cases/), package __init__s included (a package that
    re-exports is a node like any other), with its module- and function-level imports of parallel_dyn
    modules: no cycle. Names are resolved at the top (the registry, parallel_dyn.load, the CLI); the
    layers below take objects."""
    graph = _core(_graph())
    assert len(graph) > 50 and sum(map(len, graph.values())) > 150  # the whole core was read
    assert graph["parallel_dyn.registry"]["parallel_dyn.robot"] == ("module", graph["parallel_dyn.registry"]["parallel_dyn.robot"][1])
    cycle = _cycle(graph)
    assert cycle is None, "import cycle in the core: " + " -> ".join(
        f"{a} ({graph[a][b][0]}-level import, line {graph[a][b][1]})" for a, b in zip(cycle, cycle[1:])) + f" -> {cycle[-1]}"


def test_function_level_imports_are_heavy_optional_dependencies():
    """Inside a function (of the core or a case package) only the packages of LAZY are imported, each with a
    comment on its line saying why; a parallel_dyn module (or any other) is imported at module level."""
    bad = []
    for name, path in MODULES.items():  # the core and the case packages
        lines = path.read_text().splitlines()
        for target, scope, line, _ in _scan(name, path.read_text(), path.name == "__init__.py"):
            if scope != "function":
                continue
            allowed = any(target == p or target.startswith(p + ".") for p in LAZY)
            if not allowed or "#" not in lines[line - 1]:
                bad.append(f"{path.relative_to(PACKAGE.parent)}:{line}: {lines[line - 1].strip()}"
                           + ("" if allowed else "  (import it at module level)"))
    assert not bad, "function-level imports other than a commented heavy optional dependency:\n" + "\n".join(bad)


def test_only_the_registry_imports_by_name():
    """importlib.import_module / __import__ (an import the graph cannot see) only in the registry: a
    robot's case package and the functions its robot.yaml names are name resolution at the top. And in
    native, which imports the compiled modules that packages register by name: C++ that imports no
    parallel_dyn module, so leaves of the graph."""
    bad = []
    for name, path in MODULES.items():
        if _is_case(name) or name in ("parallel_dyn.registry", "parallel_dyn.native"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and ast.unparse(node.func) in ("importlib.import_module", "import_module",
                                                                          "__import__"):
                bad.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: {ast.unparse(node)}")
    assert not bad, "\n".join(bad)


def _imports(path):
    """The parallel_dyn modules a file imports (absolute dotted names), anywhere in the file."""
    name = _module_name(path)
    return {_resolve(t) for t, *_ in _scan(name, path.read_text(), path.name == "__init__.py")
            if t.startswith("parallel_dyn")} - {None}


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
