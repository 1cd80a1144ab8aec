"""The package's layering, enforced by static analysis of its source (``ast``).

Nothing under ``asymrotor_cli/`` is imported here: the import graph is read from
the files.  Every import statement counts, at module level, inside functions
and under ``if TYPE_CHECKING:`` (a typing-only cycle is still a design cycle).
The checker is a few plain functions so that the self-test can run them on a
fake package and prove that they fail when they should.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "asymrotor_cli"

# unit (subpackage or module, relative to the package) -> layer, lower first
LAYERS: dict[str, int] = {
    "errors": 0,
    "model": 1,
    "rotorfile": 2,
    "solvers": 2,
    "analyses": 3,
    "outputs": 4,
    "studies": 5,
    "cli": 6,
    "bench": 6,
    "bench_studies": 6,
}
NUMERICS: tuple[str, ...] = ("model", "solvers", "analyses")
NUMERICS_BANNED = frozenset({"matplotlib", "typer", "click", "rich", "yaml"})
OUTPUTS_BANNED = frozenset({"typer", "click", "rich"})
MAX_LINES = 600
# module name -> reason; every entry must say why the module may be bigger
EXEMPT_SIZE: dict[str, str] = {}


@dataclass(frozen=True)
class Module:
    name: str
    path: Path
    is_package: bool
    tree: ast.Module
    n_lines: int


@dataclass(frozen=True)
class Import:
    source: str
    target: str  # resolved dotted name (internal module, or the external one)
    line: int
    text: str
    eager: bool  # not inside a function: runs when the module is imported

    def where(self) -> str:
        return f"{self.source} line {self.line}: `{self.text}`"


def discover(root: Path, package: str) -> dict[str, Module]:
    """Every ``.py`` file of ``root/package`` by dotted module name."""
    modules: dict[str, Module] = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        name = ".".join(parts[:-1] if is_package else parts)
        text = path.read_text(encoding="utf-8")
        tree = ast.parse(text, filename=str(path))
        modules[name] = Module(name, path, is_package, tree, len(text.splitlines()))
    return modules


def _walk(node: ast.AST, in_function: bool = False) -> Iterator[tuple[ast.AST, bool]]:
    """Every node under ``node``, with whether it sits inside a function."""
    for child in ast.iter_child_nodes(node):
        yield child, in_function
        nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
        yield from _walk(child, nested)


def _from_base(module: Module, node: ast.ImportFrom) -> str:
    """The absolute dotted name a ``from ... import`` statement imports from."""
    if node.level == 0:
        return node.module or ""
    parts = module.name.split(".")
    if not module.is_package:
        parts = parts[:-1]
    parts = parts[: len(parts) - (node.level - 1)]
    return ".".join(parts + ([node.module] if node.module else []))


def _text(node: ast.AST) -> str:
    text = ast.unparse(node)
    return text if len(text) <= 90 else text[:87] + "..."


def imports(modules: dict[str, Module]) -> list[Import]:
    """Every import statement's edges; ``from p import m`` goes to submodule p.m if it is one."""
    found: list[Import] = []
    for module in modules.values():
        for node, in_function in _walk(module.tree):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _from_base(module, node)
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.append(sub if sub in modules else base)
            for target in dict.fromkeys(targets):
                found.append(Import(module.name, target, node.lineno, _text(node), not in_function))
    return found


def is_internal(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def unit_of(name: str, package: str) -> str | None:
    """The layer-table unit of an internal module, or None if it has none."""
    for unit in LAYERS:
        full = f"{package}.{unit}"
        if name == full or name.startswith(full + "."):
            return unit
    return None


def internal_graph(edges: list[Import], package: str) -> dict[str, list[Import]]:
    graph: dict[str, list[Import]] = {}
    for edge in edges:
        if is_internal(edge.target, package):
            graph.setdefault(edge.source, []).append(edge)
    return graph


def find_cycles(edges: list[Import], package: str) -> list[str]:
    """One cycle, with the import of each step, per strongly connected component (Tarjan)."""
    graph = internal_graph(edges, package)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[set[str]] = []

    def connect(node: str) -> None:  # recursion depth is bounded by the module count
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for edge in graph.get(node, []):
            if edge.target not in index:
                connect(edge.target)
                low[node] = min(low[node], low[edge.target])
            elif edge.target in on_stack:
                low[node] = min(low[node], index[edge.target])
        if low[node] == index[node]:
            component: set[str] = set()
            while node not in component:
                member = stack.pop()
                on_stack.discard(member)
                component.add(member)
            components.append(component)

    for node in sorted(graph):
        if node not in index:
            connect(node)
    reports = []
    for component in components:
        path = _path(graph, min(component), min(component))  # a cycle stays inside its component
        if path:
            reports.append("import cycle: " + " -> ".join(edge.where() for edge in path))
    return reports


def _path(graph: dict[str, list[Import]], start: str, goal: str) -> list[Import]:
    """The shortest chain of imports from ``start`` to ``goal`` (breadth first), or []."""
    frontier: list[tuple[str, list[Import]]] = [(start, [])]
    seen: set[str] = set()
    while frontier:
        node, path = frontier.pop(0)
        for edge in graph.get(node, []):
            if edge.target == goal:
                return path + [edge]
            if edge.target not in seen:
                seen.add(edge.target)
                frontier.append((edge.target, path + [edge]))
    return []


def layer_violations(modules: dict[str, Module], edges: list[Import], package: str) -> list[str]:
    """Upward imports, imports between different units of one layer, unlayered modules, eager facade imports."""
    reports = [
        f"{name} ({module.path.name}) is in no layer: update the layer table LAYERS in tests/test_architecture.py"
        for name, module in modules.items()
        if name != package and unit_of(name, package) is None
    ]
    for edge in edges:
        if not is_internal(edge.target, package):
            continue
        if edge.source == package:
            if edge.eager:
                reports.append(f"the facade {package}/__init__.py imports a package module eagerly: {edge.where()}")
            continue
        if edge.target == package:
            continue  # the lazy facade (e.g. __version__) may be imported from anywhere
        source, target = unit_of(edge.source, package), unit_of(edge.target, package)
        if source is None or target is None:
            if target is None and edge.target not in modules:
                reports.append(f"{edge.where()} imports {edge.target}, which is in no layer: update LAYERS")
            continue
        if LAYERS[target] > LAYERS[source]:
            upward = f"layer {LAYERS[source]} ({source}) imports layer {LAYERS[target]} ({target})"
            reports.append(f"{edge.where()}: {upward}")
        elif LAYERS[target] == LAYERS[source] and target != source:
            reports.append(f"{edge.where()}: {source} and {target} are siblings in layer {LAYERS[source]}")
    return reports


def banned_imports(edges: list[Import], package: str, units: tuple[str, ...], banned: frozenset[str]) -> list[str]:
    """Modules of ``units`` importing a banned library, directly or through the package's own modules."""
    graph = internal_graph(edges, package)
    direct: dict[str, Import] = {}
    for edge in edges:
        if edge.target.split(".")[0] in banned:
            direct.setdefault(edge.source, edge)
    reports = []
    for source in sorted({edge.source for edge in edges if unit_of(edge.source, package) in units}):
        if source in direct:
            reports.append(f"{direct[source].where()} imports a banned library")
        for offender in sorted(direct):
            if offender != source:
                path = _path(graph, source, offender)
                if path:
                    chain = " -> ".join(edge.where() for edge in [*path, direct[offender]])
                    reports.append(f"{source} reaches a banned library through the package: {chain}")
    return reports


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_violations(modules: dict[str, Module], package: str) -> list[str]:
    """``from pkg.x import _name`` and ``alias._name`` where ``alias`` is an imported package module."""
    reports = []
    for module in modules.values():
        bound: set[str] = set()
        for node, _ in _walk(module.tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if is_internal(alias.name, package):
                        bound.add(alias.asname or alias.name.split(".")[0])
            elif isinstance(node, ast.ImportFrom):
                base = _from_base(module, node)
                if not is_internal(base, package):
                    continue
                for alias in node.names:
                    if _private(alias.name):
                        reports.append(f"{module.name} line {node.lineno}: `{_text(node)}` takes private {alias.name}")
                    if f"{base}.{alias.name}" in modules:
                        bound.add(alias.asname or alias.name)
        for node, _ in _walk(module.tree):
            if isinstance(node, ast.Attribute) and _private(node.attr):
                root = node.value
                while isinstance(root, ast.Attribute):
                    root = root.value
                if isinstance(root, ast.Name) and root.id in bound:
                    where = f"{module.name} line {node.lineno}: `{_text(node)}`"
                    reports.append(f"{where} takes a private name of a package module")
    return reports


def size_violations(modules: dict[str, Module]) -> list[str]:
    return [
        f"{name} ({module.path}) has {module.n_lines} lines, over {MAX_LINES}"
        for name, module in modules.items()
        if module.n_lines > MAX_LINES and name not in EXEMPT_SIZE
    ]


@pytest.fixture(scope="module")
def package() -> tuple[dict[str, Module], list[Import]]:
    modules = discover(ROOT, PACKAGE)
    return modules, imports(modules)


def _fail(reports: list[str]) -> None:
    assert not reports, f"{len(reports)} violation(s):\n" + "\n".join(reports)


def test_no_import_cycles(package: tuple[dict[str, Module], list[Import]]) -> None:
    """The module import graph (every import statement, nested or typing-only) has no cycle."""
    _fail(find_cycles(package[1], PACKAGE))


def test_lower_layers_never_import_higher(package: tuple[dict[str, Module], list[Import]]) -> None:
    """Every import goes to the same unit or a lower layer; siblings (rotorfile, solvers)
    never import each other; every module is layered; the facade imports nothing eagerly."""
    _fail(layer_violations(*package, PACKAGE))


def test_numerics_free_of_plotting_cli_and_yaml(package: tuple[dict[str, Module], list[Import]]) -> None:
    """model, solvers and analyses never reach matplotlib, typer, click, rich or yaml, not
    even through the package's own modules; outputs never reach typer, click or rich."""
    edges = package[1]
    numerics = banned_imports(edges, PACKAGE, NUMERICS, NUMERICS_BANNED)
    _fail(numerics + banned_imports(edges, PACKAGE, ("outputs",), OUTPUTS_BANNED))


def test_no_private_names_across_modules(package: tuple[dict[str, Module], list[Import]]) -> None:
    """No module imports or reads another package module's private (single-underscore) names."""
    _fail(private_violations(package[0], PACKAGE))


def test_module_size(package: tuple[dict[str, Module], list[Import]]) -> None:
    """No module is over MAX_LINES lines unless EXEMPT_SIZE says why."""
    _fail(size_violations(package[0]))


def test_checker_detects_violations(tmp_path: Path) -> None:
    """On a fake package with a cycle, private names, banned imports and bad layering, every check fails."""
    files = {
        "__init__.py": "import fake.model.a\n",
        "errors.py": "",
        "model/__init__.py": '"""Model."""\n',
        "model/a.py": "from fake.model import b\n\ndef _hidden() -> None: ...\n",
        "model/b.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from fake.model.a import _hidden\n",
        "solvers/core.py": "import matplotlib.pyplot as plt\n\ndef f():\n    from fake.rotorfile import reader\n",
        "rotorfile/reader.py": "import yaml\n",
        "analyses/run.py": "from ..solvers import core\nfrom fake.outputs import plots\nx = core._secret\n",
        "outputs/plots.py": "import rich\n" + "x = 1\n" * MAX_LINES,
        "extra/thing.py": "",
    }
    for relative, text in files.items():
        path = tmp_path / "fake" / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    modules = discover(tmp_path, "fake")
    edges = imports(modules)

    cycles = find_cycles(edges, "fake")
    assert len(cycles) == 1 and "fake.model.a" in cycles[0] and "fake.model.b line 3" in cycles[0]
    layers = "\n".join(layer_violations(modules, edges, "fake"))
    assert "fake.extra.thing (thing.py) is in no layer" in layers
    assert "the facade fake/__init__.py imports a package module eagerly" in layers
    assert "fake.solvers.core line 4" in layers and "siblings in layer 2" in layers
    assert "fake.analyses.run line 2" in layers and "layer 3 (analyses) imports layer 4 (outputs)" in layers
    numerics = "\n".join(banned_imports(edges, "fake", NUMERICS, NUMERICS_BANNED))
    assert "fake.solvers.core line 1: `import matplotlib.pyplot as plt` imports a banned library" in numerics
    assert "fake.analyses.run reaches a banned library through the package: fake.analyses.run line 1" in numerics
    assert "fake.solvers.core line 4: `from fake.rotorfile import reader` -> fake.rotorfile.reader line 1" in numerics
    assert "fake.analyses.run line 2: `from fake.outputs import plots` -> fake.outputs.plots line 1" in numerics
    outputs = banned_imports(edges, "fake", ("outputs",), OUTPUTS_BANNED)
    assert outputs == ["fake.outputs.plots line 1: `import rich` imports a banned library"]
    private = "\n".join(private_violations(modules, "fake"))
    assert "fake.model.b line 3" in private and "takes private _hidden" in private
    assert "fake.analyses.run line 3: `core._secret`" in private
    big = tmp_path / "fake" / "outputs" / "plots.py"
    assert size_violations(modules) == [f"fake.outputs.plots ({big}) has {MAX_LINES + 1} lines, over {MAX_LINES}"]
