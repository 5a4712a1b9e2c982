"""The package layout is the architecture: files import one another one way only (imports inside
functions count), the exact side imports nothing above it, and no file is longer than 500 lines."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("muexact", "reductions")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _sources() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}


def _imports(path: Path, modules: set[str]) -> set[str]:
    """The project modules ``path`` imports anywhere (top level or inside a function)."""
    me = _module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            names = [base] + [f"{base}.{a.name}" for a in node.names]
        for n in names:
            if n in modules:
                out.add(n)
    out.discard(me)
    return out


def _graph() -> dict[str, set[str]]:
    sources = _sources()
    modules = set(sources)
    return {m: _imports(p, modules) for m, p in sources.items()}


def test_the_parser_sees_imports() -> None:
    g = _graph()
    assert "muexact.exact.solvers.risk" in g["muexact.exact.solvers.clauses"]
    assert "muexact.exact.certificate" in g["muexact.exact.check"]  # a top-level import
    assert "muexact.exact.solvers" in g["muexact.exact.check"]  # an import inside a function


def test_no_import_cycles_between_files() -> None:
    graph = _graph()
    state: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(m: str, trail: list[str]) -> None:
        state[m] = 1
        for d in sorted(graph[m]):
            # a package's __init__ re-exporting its own submodules is not a cycle of files
            if state.get(d) == 1 and not m.startswith(d + "."):
                raise AssertionError(f"import cycle: {' -> '.join([*trail, m, d])}")
            if d not in state:
                visit(d, [*trail, m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])


#: the experiments (``muexact bench``'s protocols) sit above the library: no layer imports them
EXPERIMENTS = "muexact.experiments"
#: what each layer may not import (the layers above it)
FORBIDDEN = {
    "muexact.exact": ("muexact.sequential", "muexact.planning", "muexact.commands",
                      "muexact.cli", "muexact.pyro_model", "reductions", "muexact.oracle",
                      EXPERIMENTS),
    "muexact.sequential": ("muexact.planning", "muexact.commands", "muexact.cli",
                           "muexact.exact", "reductions", "muexact.oracle", EXPERIMENTS),
    # a reduction builds on the models it reduces to (grids; scenes and primitives), never on
    # the samplers or the command line
    "reductions": ("muexact.sequential", "muexact.commands", "muexact.cli",
                   "muexact.planning.check.checker", "muexact.planning.planner_api",
                   "muexact.oracle",
                   EXPERIMENTS),
    "muexact.planning": ("muexact.commands", "muexact.cli", "reductions", "muexact.oracle",
                         EXPERIMENTS),
    # the oracle sits on top of the library (which never imports it) and under the command line
    "muexact.oracle": ("muexact.commands", "muexact.cli", EXPERIMENTS),
    # an experiment plans with the library and is run by the command line (never the reverse)
    EXPERIMENTS: ("muexact.commands", "muexact.cli", "muexact.oracle", "reductions"),
}
#: the shared top-level modules sit below every package (docs/architecture.md)
SHARED = ("muexact.errors", "muexact.rationals", "muexact.files", "muexact.jsonio",
          "muexact.interrupt", "muexact.names", "muexact.model", "muexact.mapsio",
          "muexact.probability", "muexact.interval", "muexact.loader", "muexact.cachedir",
          "muexact._lazy")
FORBIDDEN.update({m: ("muexact.exact", "muexact.sequential", "muexact.planning",
                      "muexact.commands", "muexact.cli", "muexact.pyro_model", "reductions",
                      EXPERIMENTS)
                  for m in SHARED})
#: the one library file outside the experiments that may import them: the command that runs them
EXPERIMENT_RUNNERS = ("muexact.commands.bench",)


def test_layers_import_downwards_only() -> None:
    bad = []
    for m, deps in _graph().items():
        for layer, above in FORBIDDEN.items():
            if m == layer or m.startswith(layer + "."):
                bad += [f"{m} imports {d}" for d in deps
                        if any(d == a or d.startswith(a + ".") for a in above)]
    assert not bad, bad


def test_only_the_bench_command_imports_the_experiments() -> None:
    # every module in muexact/ and reductions/ (top-level ones and the CLI included) but the
    # experiments themselves and the command that runs them
    users = sorted(m for m, deps in _graph().items()
                   if not (m == EXPERIMENTS or m.startswith(EXPERIMENTS + "."))
                   and m not in EXPERIMENT_RUNNERS
                   and any(d == EXPERIMENTS or d.startswith(EXPERIMENTS + ".") for d in deps))
    assert not users, users
    assert any(d.startswith(EXPERIMENTS + ".") for d in _graph()["muexact.commands.bench"])


def test_top_level_reads_as_the_architecture() -> None:
    subpackages = {p.name for p in (ROOT / "muexact").iterdir()
                   if p.is_dir() and (p / "__init__.py").exists()}
    assert subpackages == {"exact", "sequential", "planning", "commands", "schemas", "oracle",
                           "experiments"}


def test_no_file_over_500_lines() -> None:
    long = {str(p.relative_to(ROOT)): n for p in _sources().values()
            if (n := len(p.read_text().splitlines())) > 500}
    assert not long, long


#: private names still used across files (none left; an entry needs a reason beside it)
PRIVATE_IMPORTS_BEING_REMOVED: set[tuple[str, str]] = set()


def _private_uses(source: str, me: str, modules: set[str]) -> set[str]:
    """Private names of other project files that module ``me`` uses: ``from m import _x``, and
    ``m._x`` on a name bound to a project module (``import a.m as m``, ``from a import m``)."""
    tree = ast.parse(source)
    bound: dict[str, str] = {}  # local name -> project module
    out: set[str] = set()

    def private(name: str) -> bool:
        return name.startswith("_") and not name.startswith("__")

    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and not node.level:
            for a in node.names:
                full = f"{node.module}.{a.name}"
                if full in modules:
                    bound[a.asname or a.name] = full
                elif private(a.name) and node.module in modules and node.module != me:
                    out.add(full)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name in modules and a.asname:
                    bound[a.asname] = a.name
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and private(node.attr)
                and isinstance(node.value, ast.Name) and bound.get(node.value.id, me) != me):
            out.add(f"{bound[node.value.id]}.{node.attr}")
    return out


def test_the_private_check_sees_both_spellings() -> None:
    text = ("from muexact.exact.solvers.sat import _Sat\nfrom muexact.exact.solvers import sat\n"
            "import muexact.planning.native.kernels as k\nsat._x(); k._separates; k.UNKNOWN\n")
    found = _private_uses(text, "muexact.probe", set(_sources()))
    assert found == {"muexact.exact.solvers.sat._Sat", "muexact.exact.solvers.sat._x",
                     "muexact.planning.native.kernels._separates"}
    # a file's own private names are its business
    assert _private_uses(text, "muexact.exact.solvers.sat", set(_sources())) == \
        {"muexact.planning.native.kernels._separates"}


def test_no_private_names_used_across_files() -> None:
    # the library, the reductions and the benchmarks (tests may look inside what they test)
    modules = set(_sources())
    files = {**_sources(), **{_module_name(p): p for p in (ROOT / "benchmarks").glob("*.py")}}
    bad = sorted((m, name) for m, p in files.items()
                 for name in _private_uses(p.read_text(), m, modules)
                 if (m, name) not in PRIVATE_IMPORTS_BEING_REMOVED)
    assert not bad, bad


def test_architecture_page_names_every_module() -> None:
    # docs/architecture.md is where a newcomer looks for a module: a new one must be listed there
    page = (ROOT / "docs" / "architecture.md").read_text()
    missing = sorted(
        str(p.relative_to(ROOT))
        for pkg in ("exact", "sequential", "planning", "oracle", "experiments")
        for p in (ROOT / "muexact" / pkg).rglob("*.py")
        if p.stem != "__init__" and f"`{p.stem}`" not in page
    ) + sorted(str(p.relative_to(ROOT)) for p in (ROOT / "reductions").glob("*.py")
               if p.stem != "__init__" and f"`{p.stem}`" not in page)
    assert not missing, missing


#: ``x._name`` reads across objects still allowed, each with its reason
PRIVATE_READS_ALLOWED = {
    # an argparse namespace field the command line sets itself (set_defaults(_run=...))
    ("muexact.cli", "args._run"),
    # numba's cache internals (a third party's, read defensively: see jitcache.is_cold)
    ("muexact.planning.native.jitcache", "dispatcher._cache"),
    ("muexact.planning.native.jitcache", "dispatcher._cache._cache_file"),
    ("muexact.planning.native.jitcache", "dispatcher._cache._cache_file._load_index"),
}
#: a NamedTuple's public API is spelt with a leading underscore
NAMEDTUPLE_API = {"_fields", "_replace", "_asdict", "_make", "_field_defaults"}


def _private_reads(source: str, modules: set[str]) -> set[str]:
    """``x._name`` where ``x`` is not ``self``, ``cls``, the enclosing class or a module bound
    by an import (those the test above sees): one object reading another's private state."""
    tree = ast.parse(source)
    module_names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            module_names.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            module_names.update(a.asname or a.name for a in node.names
                                if f"{node.module}.{a.name}" in modules)
    own: set[int] = set()  # Attribute nodes reading the enclosing class's own names
    for cls in (n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)):
        own.update(id(n) for n in ast.walk(cls) if isinstance(n, ast.Attribute)
                   and isinstance(n.value, ast.Name) and n.value.id == cls.name)
    out = set()
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                and not node.attr.startswith("__") and node.attr not in NAMEDTUPLE_API
                and id(node) not in own):
            v = node.value
            if isinstance(v, ast.Name) and (v.id in ("self", "cls") or v.id in module_names):
                continue
            out.add(ast.unparse(node))
    return out


def test_the_private_read_check_sees_other_objects() -> None:
    text = ("import os\nclass A:\n    def f(self, other):\n        os._exit; self._x; A._y\n"
            "        t._replace(); return other._store, other.b._c\n")
    assert _private_reads(text, set(_sources())) == {"other._store", "other.b._c"}


def test_no_private_attributes_read_across_objects() -> None:
    modules = set(_sources())
    files = {**_sources(), **{_module_name(p): p for p in (ROOT / "benchmarks").glob("*.py")}}
    bad = sorted((m, r) for m, p in files.items() for r in _private_reads(p.read_text(), modules)
                 if (m, r) not in PRIVATE_READS_ALLOWED)
    assert not bad, bad


#: the most parameters a function may take (a longer list wants named groups: kernel_arrays)
MAX_PARAMETERS = 20


def test_no_function_takes_over_20_parameters() -> None:
    long = []
    for m, p in _sources().items():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                a = node.args
                n = (len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None)
                     + (a.kwarg is not None))
                if n > MAX_PARAMETERS:
                    long.append(f"{m}.{getattr(node, 'name', '<lambda>')}: {n}")
    assert not long, long
