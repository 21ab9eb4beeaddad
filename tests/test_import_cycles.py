"""No import cycle inside any of our packages, counting imports inside functions (which hide cycles).

Read from the source (no module is imported): every `import` and `from ... import` anywhere in a module,
at the top, in a function or under `if TYPE_CHECKING:`, is an edge to the module it names, and any cycle
among the modules of one package fails.
"""

from __future__ import annotations

import pytest
from imports_testlib import PACKAGES, imports_of, package_modules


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
