"""Where the scripted solver sets objects down for "arrange", and which way it pushes for "push object".

Spots sit on free floor near the solver (1 m clear of walls and furniture, 0.35 m of other objects), in the
shape asked for, sized inside the judge's tolerances (`sim.tasks.arrangements`): a line 0.6 m apart, a
cluster within 0.32 m of its middle, a circle of radius 0.6 m, two objects side by side 0.12 m apart.
"""

from __future__ import annotations

import math

import numpy as np

from sim.scene import SceneObject, SceneState
from sim.scripted import placing

LINE_SPACING_M = 0.6
CLUSTER_RADIUS_M = 0.32
CIRCLE_RADIUS_M = 0.6
SIDE_GAP_M = 0.12
PUSH_CLEAR_M = 1.0
"""Free floor the solver wants ahead of an object before pushing it that way."""


def _radius(o: SceneObject) -> float:
    return max(o.aabb_max_m[0] - o.aabb_min_m[0], o.aabb_max_m[1] - o.aabb_min_m[1]) / 2


def shape_offsets(arrangement: str, objects: list[SceneObject]) -> list[tuple[float, float]]:
    """Returns the spots of an arrangement around (0, 0), one per object, in the shape's own frame."""
    n = len(objects)
    if arrangement == "line":
        return [(k * LINE_SPACING_M, 0.0) for k in range(n)]
    if arrangement in ("cluster", "circle"):
        r = CLUSTER_RADIUS_M if arrangement == "cluster" else CIRCLE_RADIUS_M
        return [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n)) for k in range(n)]
    if arrangement == "side_by_side":
        a, b = objects
        return [(0.0, 0.0), (_radius(a) + _radius(b) + SIDE_GAP_M, 0.0)]
    raise ValueError(f"arrangement: {arrangement!r}")


def shape_spots(
    scene: SceneState,
    pos: tuple[float, float],
    arrangement: str,
    objects: list[SceneObject],
    rng: np.random.Generator,
) -> list[tuple[float, float]] | None:
    """Returns free floor spots for the objects in an arrangement near `pos` (nearest of 200 draws), or None."""
    offsets = shape_offsets(arrangement, objects)
    moving = {o.index for o in objects}
    best = None
    for _ in range(200):
        x, y = pos[0] + rng.uniform(-2.5, 2.5), pos[1] + rng.uniform(-2.5, 2.5)
        a = rng.uniform(0, 2 * math.pi)
        c, s = math.cos(a), math.sin(a)
        points = [(x + c * dx - s * dy, y + s * dx + c * dy) for dx, dy in offsets]
        if not all(placing.floor_free(scene, px, py, 1.0) for px, py in points):
            continue
        clear = all(
            math.hypot(o.centre_m[0] - px, o.centre_m[1] - py) > 0.35
            for o in scene.objects
            if o.index not in moving
            for px, py in points
        )
        if clear:
            d = min(math.dist(pos, p) for p in points)
            if best is None or d < best[0]:
                best = (d, points)
    return None if best is None else best[1]


def push_directions(
    scene: SceneState, target: SceneObject, me: tuple[float, float]
) -> list[tuple[float, float]]:
    """Returns unit floor directions to push an object in, with free floor ahead of it, the ones pointing
    away from the solver first (so it need not walk round the object)."""
    cx, cy = target.centre_m[0], target.centre_m[1]
    away = math.atan2(cy - me[1], cx - me[0])
    out = []
    for k in range(16):
        a = 2 * math.pi * k / 16
        u = (math.cos(a), math.sin(a))
        ahead = all(
            placing.floor_free(scene, cx + u[0] * t, cy + u[1] * t, 0.35)
            for t in np.linspace(0.2, PUSH_CLEAR_M, 5)
        )
        behind = placing.floor_free(scene, cx - u[0] * 0.9, cy - u[1] * 0.9, 0.35)
        if ahead and behind:
            out.append((abs(math.atan2(math.sin(a - away), math.cos(a - away))), u))
    return [u for _, u in sorted(out)]
