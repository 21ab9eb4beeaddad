"""Path planning for scripted players: an occupancy grid of the L-shaped room and A* over it.

The grid marks what an avatar's centre may not enter: the outside of the floor plan and furniture
footprints (`SceneFurniture.aabb`), both inflated by the avatar radius, and low wall shelves (which an
avatar's body hits). Small objects on the floor and the other avatar are pushable or move, so they only
add cost: a path goes around them when it can and through them when it must.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from sim.room_spec import floor_contains
from sim.sampling import AVATAR_RADIUS_M
from sim.scene import SceneState

CELL_M = 0.1
"""Grid resolution."""
CLEARANCE_M = AVATAR_RADIUS_M + 0.05
"""How far an avatar's centre keeps from walls and furniture."""
SOFT_COST = 6.0
"""Extra cost of a cell next to a small floor object or the other avatar (per cell entered)."""
_SHELF_HALF_WIDTH_M = 0.7  # the widest shelf (1.4 m); `Landmark` carries no width
_SHELF_DEPTH_M = 0.3
_AVATAR_TOP_M = 1.25  # shelves below this hit an avatar's body
_NEIGHBOURS = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0)) + tuple(
    (dx, dy, math.sqrt(2.0)) for dx in (1, -1) for dy in (1, -1)
)


@dataclass(frozen=True)
class Goal:
    """Where to go: within `radius_m` of a point, or of an axis-aligned box's footprint."""

    lo: tuple[float, float]
    """Low corner of the target footprint (equal to `hi` for a point)."""
    hi: tuple[float, float]
    """High corner of the target footprint."""
    radius_m: float
    """Arrival distance from the footprint."""

    @classmethod
    def point(cls, x: float, y: float, radius_m: float) -> Goal:
        """Returns a goal around a point."""
        return cls((x, y), (x, y), radius_m)

    def distance(self, x: float, y: float) -> float:
        """Returns the floor distance from (x, y) to the target footprint."""
        dx = max(self.lo[0] - x, 0.0, x - self.hi[0])
        dy = max(self.lo[1] - y, 0.0, y - self.hi[1])
        return math.hypot(dx, dy)

    def reached(self, x: float, y: float) -> bool:
        """Returns whether (x, y) is within the arrival distance."""
        return self.distance(x, y) <= self.radius_m


class OccupancyGrid:
    """Blocked cells (walls, furniture, low shelves) of one room, plus per-plan soft costs."""

    def __init__(self, scene: SceneState, clearance_m: float = CLEARANCE_M) -> None:
        w, d = scene.room_size_m
        self.size_m, self.notch_m = scene.room_size_m, scene.notch_m
        self.nx, self.ny = int(math.ceil(w / CELL_M)), int(math.ceil(d / CELL_M))
        xs = (np.arange(self.nx) + 0.5) * CELL_M
        ys = (np.arange(self.ny) + 0.5) * CELL_M
        gx, gy = np.meshgrid(xs, ys, indexing="ij")  # (nx, ny)
        nw, nd = scene.notch_m
        c = clearance_m
        inside = (gx >= c) & (gx <= w - c) & (gy >= c) & (gy <= d - c)
        inside &= ~((gx > w - nw - c) & (gy > d - nd - c))
        blocked = ~inside
        for f in scene.furniture:
            blocked |= _in_box(gx, gy, f.aabb_min_m, f.aabb_max_m, c)
        for lm in scene.landmarks:
            if lm.kind == "shelf" and lm.pos_m[2] < _AVATAR_TOP_M:
                along_x = lm.wall % 2 == 0  # walls 0, 2, 4 run along x (see `sim.room_spec`)
                hx, hy = (
                    (_SHELF_HALF_WIDTH_M, _SHELF_DEPTH_M / 2)
                    if along_x
                    else (_SHELF_DEPTH_M / 2, _SHELF_HALF_WIDTH_M)
                )
                x, y = lm.pos_m[0], lm.pos_m[1]
                blocked |= _in_box(gx, gy, (x - hx, y - hy), (x + hx, y + hy), c)
        self.gx, self.gy = gx, gy
        self.blocked = blocked

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """Returns the grid cell containing (x, y), clamped to the grid."""
        i = min(self.nx - 1, max(0, int(x / CELL_M)))
        j = min(self.ny - 1, max(0, int(y / CELL_M)))
        return i, j

    def centre(self, i: int, j: int) -> tuple[float, float]:
        """Returns the centre of a cell."""
        return (i + 0.5) * CELL_M, (j + 0.5) * CELL_M

    def free(self, x: float, y: float) -> bool:
        """Returns whether an avatar centre may stand at (x, y)."""
        if not floor_contains(self.size_m, self.notch_m, x, y):
            return False
        return not self.blocked[self.cell(x, y)]

    def line_free(self, a: tuple[float, float], b: tuple[float, float], step_m: float = 0.05) -> bool:
        """Returns whether the straight segment a-b crosses no blocked cell."""
        n = max(1, int(math.dist(a, b) / step_m))
        for k in range(n + 1):
            t = k / n
            if self.blocked[self.cell(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)]:
                return False
        return True

    def soft_costs(self, scene: SceneState, role: str, ignore: frozenset[int] = frozenset()) -> np.ndarray:
        """Returns per-cell extra costs near small floor objects (except `ignore`) and the other avatar."""
        cost = np.zeros(self.blocked.shape)
        for o in scene.objects:
            if o.index in ignore or o.held_by is not None or o.aabb_min_m[2] > 0.15:
                continue
            cost[_in_box(self.gx, self.gy, o.aabb_min_m, o.aabb_max_m, AVATAR_RADIUS_M + 0.05)] += SOFT_COST
        for other, a in scene.avatars.items():
            if other != role:
                near = np.hypot(self.gx - a.pos_m[0], self.gy - a.pos_m[1]) < 2 * AVATAR_RADIUS_M + 0.15
                cost[near] += 4 * SOFT_COST
        return cost


def plan_path(
    grid: OccupancyGrid, start: tuple[float, float], goal: Goal, cost: np.ndarray | None = None
) -> list[tuple[float, float]]:
    """Returns waypoints from `start` to the nearest free point of `goal` (A*, 8-connected cells).

    The start cell may be blocked (an avatar pushed against furniture): the search leaves it. When no free
    cell meets the goal, the path ends at the reachable cell closest to it.
    """
    nx, ny = grid.nx, grid.ny
    blocked = grid.blocked
    extra = cost if cost is not None else np.zeros(blocked.shape)
    si, sj = grid.cell(*start)
    if goal.reached(*start):
        return [start]
    g = {(si, sj): 0.0}
    parent: dict[tuple[int, int], tuple[int, int] | None] = {(si, sj): None}
    heur = lambda i, j: max(0.0, goal.distance(*grid.centre(i, j)) - goal.radius_m) / CELL_M  # noqa: E731
    frontier = [(heur(si, sj), 0.0, si, sj)]
    best, best_h = (si, sj), heur(si, sj)
    end = None
    while frontier:
        _, gc, i, j = heapq.heappop(frontier)
        if gc > g[(i, j)]:
            continue
        x, y = grid.centre(i, j)
        if goal.reached(x, y) and not blocked[i, j]:
            end = (i, j)
            break
        h = heur(i, j)
        if h < best_h and not blocked[i, j]:
            best, best_h = (i, j), h
        for di, dj, step in _NEIGHBOURS:
            a, b = i + di, j + dj
            if not (0 <= a < nx and 0 <= b < ny) or blocked[a, b]:
                continue
            if di and dj and (blocked[i + di, j] or blocked[i, j + dj]):
                continue  # no corner cutting
            ng = gc + step + extra[a, b]
            if ng < g.get((a, b), math.inf):
                g[(a, b)] = ng
                parent[(a, b)] = (i, j)
                heapq.heappush(frontier, (ng + heur(a, b), ng, a, b))
    node = end if end is not None else best
    cells = []
    while node is not None:
        cells.append(node)
        node = parent[node]
    cells.reverse()
    points = [start] + [grid.centre(i, j) for i, j in cells[1:]]
    return smooth(grid, points)


def smooth(grid: OccupancyGrid, points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Returns the path with every waypoint dropped that a straight free line can skip."""
    if len(points) <= 2:
        return points
    out = [points[0]]
    k = 0
    while k < len(points) - 1:
        far = k + 1
        for m in range(len(points) - 1, k + 1, -1):
            if grid.line_free(points[k], points[m]):
                far = m
                break
        out.append(points[far])
        k = far
    return out


def _in_box(gx: np.ndarray, gy: np.ndarray, lo, hi, margin: float) -> np.ndarray:
    return (gx >= lo[0] - margin) & (gx <= hi[0] + margin) & (gy >= lo[1] - margin) & (gy <= hi[1] + margin)
