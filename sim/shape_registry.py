"""Every catalogue type's shape by name: the builders of `sim.furniture` and `sim.objects`, each built once.

This module imports both definition modules at the top, so the registry is complete whichever module a
caller imported first, and `sim.shapes` (which the definitions import) needs no import back.
"""

from __future__ import annotations

from sim import furniture, objects
from sim.shapes import Builder, Shape

_twice = sorted(furniture.BUILDERS.keys() & objects.BUILDERS.keys())
if _twice:
    raise ValueError(f"shapes {_twice} are defined both in sim.furniture and in sim.objects")

BUILDERS: dict[str, Builder] = {**furniture.BUILDERS, **objects.BUILDERS}
"""Every catalogue type's shape builder, by catalogue name."""
_BUILT: dict[str, Shape] = {}


def get_shape(name: str) -> Shape:
    """Returns the (cached) shape of a catalogue type."""
    if name not in _BUILT:
        if name not in BUILDERS:
            raise ValueError(f"shape: {name!r} is not a catalogue type; allowed: {sorted(BUILDERS)}")
        built = BUILDERS[name]()
        if built.name != name:
            raise ValueError(f"shape builder for {name!r} returned a shape named {built.name!r}")
        _BUILT[name] = built
    return _BUILT[name]


def registered_shapes() -> tuple[str, ...]:
    """Returns every catalogue type that has a shape."""
    return tuple(BUILDERS)
