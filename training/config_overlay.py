"""Training config YAML with overlays: a file may name a `base:` file and state only the keys that differ.

An experiment arm (`configs/experiments/`) is a recipe (`configs/train/`) with a few keys changed:

    base: ../train/bgra_small.yaml         # relative to this file's directory
    out: runs/finetune_bgra_small
    time_budget_s: 900
    discriminator_overrides: {history: 8}  # merged into the base's overrides

`resolve_config(path)` reads the chain of bases (a base may have a base of its own) and merges it from
the root down. A key's value replaces the base's, except that a mapping (`agent:`,
`discriminator_overrides:`) merges key by key into the base's mapping (recursively), so an overlay states
only the entries it changes; a list (`data:`) replaces the base's whole. An overlay cannot delete a key
of its base's mapping, nor change its base's `kind:`. With `fields`, every file of the chain is checked
against the config's fields, so a misspelt key is an error naming the file and the key, never a new
field. A missing base file and a chain of bases that comes back on itself are errors too.

No torch here: `training.rl.config` (imported by the `playroom` parser) uses it.
"""

from __future__ import annotations

import os
from collections.abc import Collection
from pathlib import Path

BASE = "base"
"""The key naming a file's base config, a path relative to the file's directory."""


def resolve_config(path: str | Path, fields: Collection[str] | None = None, owner: str = "config") -> dict:
    """Returns the mapping of a config YAML with its chain of `base:` files merged in (no `base` key).

    `fields`, when given, are the keys a file may set (`owner`'s fields, `kind` included where it has
    one); a file of the chain that sets any other key is a ValueError naming that file and the key.
    """
    chain = _chain(Path(path))
    values: dict = {}
    for index, (file, mapping) in enumerate(reversed(chain)):  # the root base first
        if fields is not None:
            unknown = set(mapping) - set(fields)
            if unknown:
                raise ValueError(
                    f"{file}: unknown fields {sorted(unknown)} (not fields of {owner}); "
                    f"allowed: {sorted(fields)}"
                )
        if index and "kind" in mapping and mapping["kind"] != values.get("kind", "bc"):
            raise ValueError(
                f"{file}: kind {mapping['kind']!r}, but its base is kind {values.get('kind', 'bc')!r}; "
                "an overlay keeps its base's kind (drop `kind:` from it)"
            )
        values = _merge(values, mapping)
    return values


def _chain(path: Path) -> list[tuple[Path, dict]]:
    """Returns [(file, its mapping without `base`)] from `path` to the root base."""
    import yaml

    chain: list[tuple[Path, dict]] = []
    seen: list[Path] = []
    current = path
    while True:
        if current.resolve() in seen:
            names = " -> ".join(str(file) for file, _ in chain) + f" -> {current}"
            raise ValueError(f"{path}: its bases form a cycle ({names}); the last base must have none")
        seen.append(current.resolve())
        if not current.is_file():
            if chain:
                raise FileNotFoundError(
                    f"{chain[-1][0]}: base {current} does not exist (a base is a path relative to the "
                    "file that names it, e.g. base: ../train/bgra_small.yaml)"
                )
            raise FileNotFoundError(f"{current}: no such config file")
        mapping = yaml.safe_load(current.read_text(encoding="utf-8")) or {}
        if not isinstance(mapping, dict):
            raise ValueError(f"{current}: need a mapping of config fields, got {type(mapping).__name__}")
        base = mapping.pop(BASE, None)
        chain.append((current, mapping))
        if base is None:
            return chain
        if not isinstance(base, str) or not base:
            raise ValueError(
                f"{current}: base: {base!r}; need the path of a YAML file relative to this one "
                "(e.g. ../train/bgra_small.yaml)"
            )
        current = Path(os.path.normpath(current.parent / base))


def _merge(base: dict, overlay: dict) -> dict:
    """Returns `base` with `overlay`'s values: mappings merged key by key, anything else replaced."""
    merged = dict(base)
    for key, value in overlay.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = value
    return merged
