"""Our packages' imports read from the source: every `import` anywhere in a module, functions included."""

from __future__ import annotations

import ast
from pathlib import Path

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
