"""The Playroom's repository of objects, furniture, colours and sizes (paper, appendix "Playroom
Environment Description", table "The total repository of objects and colours")."""

from __future__ import annotations

import json
from functools import cache
from importlib import resources

_CATALOGUE = json.loads(resources.files("sim").joinpath("data/playroom_catalogue.json").read_text())

SMALL_OBJECTS: tuple[str, ...] = tuple(_CATALOGUE["small_objects"])
"""The 23 small object types that can be picked up."""
FURNITURE: tuple[str, ...] = tuple(_CATALOGUE["furniture"])
"""The 10 furniture types, placed against walls and never moved."""
OBJECT_COLOURS: tuple[str, ...] = tuple(_CATALOGUE["object_colours"])
"""The 10 colours applied at random to objects and furniture."""
WALL_COLOURS: tuple[str, ...] = tuple(_CATALOGUE["wall_and_ceiling_colours"])
"""The 8 lighter shades walls and ceilings take."""
SIZES: tuple[str, ...] = ("small", "medium", "large")
"""The paper's three object sizes; `SIZE_SCALE` gives each its uniform scale factor."""
assert len(SIZES) == _CATALOGUE["object_sizes"]

SIZE_SCALE: dict[str, float] = {"small": 0.8, "medium": 1.0, "large": 1.25}
"""Uniform scale of a small object per size (our choice; the paper gives no numbers)."""
FURNITURE_SIZE_SCALE: dict[str, float] = {"small": 0.9, "medium": 1.0, "large": 1.1}
"""Furniture varies less, so that it still fits against the shortest walls."""
CONTAINERS: frozenset[str] = frozenset({"storage box", "chest"})
"""Furniture with an open interior that small objects can be put into."""

OBJECT_RGB: dict[str, tuple[float, float, float]] = {
    "aquamarine": (0.30, 0.95, 0.78),
    "blue": (0.12, 0.28, 0.95),
    "green": (0.13, 0.72, 0.18),
    "magenta": (0.92, 0.10, 0.85),
    "orange": (1.00, 0.52, 0.05),
    "purple": (0.50, 0.18, 0.75),
    "pink": (1.00, 0.60, 0.75),
    "red": (0.90, 0.08, 0.08),
    "white": (0.95, 0.95, 0.95),
    "yellow": (1.00, 0.90, 0.10),
}
"""Linear RGB in [0, 1] for each object colour, chosen to stay distinct at 96x72."""

WALL_RGB: dict[str, tuple[float, float, float]] = {
    "light red": (0.93, 0.74, 0.72),
    "light blue": (0.73, 0.82, 0.93),
    "light yellow": (0.95, 0.92, 0.72),
    "light green": (0.76, 0.91, 0.74),
    "light purple": (0.84, 0.77, 0.92),
    "light orange": (0.96, 0.83, 0.68),
    "light aquamarine": (0.72, 0.93, 0.88),
    "light magenta": (0.93, 0.74, 0.90),
}
"""Linear RGB for the wall and ceiling shades."""

DETAIL_RGB: dict[str, tuple[float, float, float]] = {
    "dark": (0.10, 0.10, 0.11),
    "light": (0.92, 0.92, 0.90),
    "wood": (0.55, 0.38, 0.22),
    "leaf": (0.15, 0.55, 0.15),
    "glass": (0.55, 0.75, 0.90),
    "metal": (0.62, 0.64, 0.66),
    "beak": (1.00, 0.55, 0.00),
    "spine": (0.20, 0.26, 0.45),
}
"""Fixed colours of details (wheels, windows, leaves) that do not take the object's colour."""

for _name in OBJECT_COLOURS:
    assert _name in OBJECT_RGB, _name
for _name in WALL_COLOURS:
    assert _name in WALL_RGB, _name


@cache
def paper_probe_scores() -> dict[str, dict[str, float]]:
    """Returns the paper's scripted probe task success rates, per agent row and task column."""
    table = _CATALOGUE["scripted_probe_task_scores_from_the_paper"]
    columns = table["columns"]
    return {row: dict(zip(columns, values, strict=True)) for row, values in table.items() if row != "columns"}


def rgb_of(colour: str) -> tuple[float, float, float]:
    """Returns the RGB of an object colour, a wall colour or a detail colour name."""
    for table in (OBJECT_RGB, WALL_RGB, DETAIL_RGB):
        if colour in table:
            return table[colour]
    raise ValueError(
        f"colour: {colour!r} is not a catalogue colour; allowed: {sorted(OBJECT_RGB) + sorted(WALL_RGB)}"
    )
