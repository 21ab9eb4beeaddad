"""No import cycle inside any of our packages, counting imports inside functions (which hide cycles).

Read from the source (no module is imported): every `import` and `from ... import` anywhere in a module,
at the top, in a function or under `if TYPE_CHECKING:`, is an edge to the module it names, and any cycle
among the modules of one package fails.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("sim", "recordings", "agent_server", "playclient", "training", "playroom_cli")


def module_name(path: Path, root: Path) -> str:
    """Returns the dotted name of a source file under `root` ("sim.tasks" for sim/tasks/__init__.py)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_modules(package: str, root: Path = ROOT) -> dict[str, Path]:
    """Returns every module of `package` (a directory under `root`) by dotted name."""
    return {module_name(p, root): p for p in sorted((root / package).rglob("*.py"))}


def imports_of(name: str, path: Path, known: dict[str, Path]) -> dict[str, int]:
    """Returns the modules of `known` that module `name` imports anywhere, each with its first line."""
    edges: dict[str, int] = {}
    package_parts = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package_parts[: len(package_parts) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            # `from sim import furniture` imports the module sim.furniture; `from sim.world import X`, sim.world.
            targets = [
                f"{source}.{alias.name}" if f"{source}.{alias.name}" in known else source
                for alias in node.names
            ]
        for target in targets:
            if target in known and target != name:
                edges.setdefault(target, node.lineno)
    return edges


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """Returns the strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return found


@pytest.mark.parametrize("package", PACKAGES)
def test_no_import_cycle_inside_the_package(package):
    modules = package_modules(package)
    graph = {name: imports_of(name, path, modules) for name, path in modules.items()}
    problems = []
    for component in cycles(graph):
        edges = [
            f"{a} (line {graph[a][b]}) imports {b}" for a in component for b in graph[a] if b in component
        ]
        problems.append(" <-> ".join(component) + ":\n    " + "\n    ".join(edges))
    assert not problems, (
        "import cycles (move what both sides need into a module below them, or one that imports both at "
        "the top; an import inside a function only hides the cycle):\n  " + "\n  ".join(problems)
    )


def test_the_checker_sees_a_cycle_hidden_in_a_function(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("from pkg.b import g\n")
    (package / "b.py").write_text("def g():\n    from pkg import a\n")
    (package / "c.py").write_text("from . import a\n")
    modules = package_modules("pkg", tmp_path)
    graph = {name: imports_of(name, path, modules) for name, path in modules.items()}
    assert graph["pkg.b"] == {"pkg.a": 2} and graph["pkg.c"] == {"pkg.a": 1}
    assert cycles(graph) == [["pkg.a", "pkg.b"]]
