"""Arrange: a named group of objects moved into a simple shape (a line, a cluster, a circle, side by side).

The paper's prompt asks for "a simple arrangement" and names none; the four shapes, how many objects each
takes (`sim.instructions.ARRANGEMENT_MEMBERS`) and every tolerance below are ours. Members are judged on the
floor plane by their centres; none may be held. A line is the "make a row" rule (`sim.tasks.games.Row`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from sim.instructions import ARRANGEMENT_MEMBERS, ARRANGEMENTS
from sim.relations import entity
from sim.scene import SceneObject, SceneState
from sim.tasks.base import Task, Verdict, pending, won
from sim.tasks.games import ROW_MAX_OFFSET_M, ROW_MIN_SPREAD_M, row_fit

CLUSTER_RADIUS_M = 0.5
"""Cluster: every centre within this of the members' centroid."""
CIRCLE_MIN_RADIUS_M = 0.3
"""Circle: the mean distance of the centres from their centroid is at least this (not a heap)."""
CIRCLE_RADIUS_TOLERANCE = 0.3
"""Circle: each centre's distance from the centroid within this fraction of the mean distance."""
CIRCLE_MAX_GAP = 1.6
"""Circle: the largest angle between neighbours around the centroid at most this times 2 pi / n (the
members go all the way round, not along an arc)."""
SIDE_BY_SIDE_GAP_M = 0.25
"""Side by side: the two footprints at most this far apart on the floor plane."""
SIDE_BY_SIDE_HEIGHT_M = 0.05
"""Side by side: their bottoms at most this far apart in height (next to each other, not stacked)."""


def shape_fit(arrangement: str, objects: list[SceneObject]) -> tuple[bool, str]:
    """Returns whether objects form an arrangement, and the measure in words."""
    xy = np.array([o.centre_m[:2] for o in objects])  # (N, 2)
    if arrangement == "line":
        offset, spread = row_fit(xy)
        ok = offset <= ROW_MAX_OFFSET_M and spread >= ROW_MIN_SPREAD_M
        return ok, f"offset {offset:.2f} m, spread {spread:.2f} m"
    radii = np.hypot(*(xy - xy.mean(axis=0)).T)  # (N,)
    if arrangement == "cluster":
        return bool(radii.max() <= CLUSTER_RADIUS_M), f"farthest {radii.max():.2f} m from the middle"
    if arrangement == "circle":
        mean = float(radii.mean())
        centred = xy - xy.mean(axis=0)
        angles = np.sort(np.arctan2(centred[:, 1], centred[:, 0]))
        gaps = np.diff(np.concatenate([angles, angles[:1] + 2 * math.pi]))
        spread = float(np.abs(radii - mean).max()) / max(mean, 1e-9)
        ok = mean >= CIRCLE_MIN_RADIUS_M and spread <= CIRCLE_RADIUS_TOLERANCE
        ok = ok and float(gaps.max()) <= CIRCLE_MAX_GAP * 2 * math.pi / len(objects)
        return ok, f"radius {mean:.2f} m, off by {spread:.0%}, widest gap {math.degrees(gaps.max()):.0f} deg"
    if arrangement == "side_by_side":
        a, b = objects
        gap = _box_gap(a, b)
        dz = abs(a.aabb_min_m[2] - b.aabb_min_m[2])
        ok = gap <= SIDE_BY_SIDE_GAP_M and dz <= SIDE_BY_SIDE_HEIGHT_M
        return ok, f"{gap:.2f} m apart, bottoms {dz:.2f} m apart in height"
    raise ValueError(f"arrangement: {arrangement!r}; allowed: {ARRANGEMENTS}")


def _box_gap(a: SceneObject, b: SceneObject) -> float:
    """Returns the floor-plane distance between two footprints (0 when they overlap)."""
    dx = max(b.aabb_min_m[0] - a.aabb_max_m[0], 0.0, a.aabb_min_m[0] - b.aabb_max_m[0])
    dy = max(b.aabb_min_m[1] - a.aabb_max_m[1], 0.0, a.aabb_min_m[1] - b.aabb_max_m[1])
    return math.hypot(dx, dy)


@dataclass(frozen=True, kw_only=True)
class Arrange(Task):
    """Arrange the X, Y (and Z ...) in a line / a cluster / a circle / side by side: one distinct object per
    member, none held, in the shape (`shape_fit`): a line as "make a row" (within 0.15 m of one line,
    spanning 0.5 m); a cluster with every centre within 0.5 m of the centroid; a circle of 4 or more with
    centres 0.3 m or more from the centroid, each within 30% of their mean distance, and no gap between
    neighbours wider than 1.6 times an even share of the turn; side by side, two footprints at most 0.25 m
    apart with their bottoms within 0.05 m in height."""

    members: tuple[tuple[str, ...], ...]
    """Per named member, the keys of the objects that count as it."""
    arrangement: str
    """One of `sim.instructions.ARRANGEMENTS`."""

    name: ClassVar[str] = "arrange"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.arrangement not in ARRANGEMENTS:
            raise ValueError(f"Arrange.arrangement: {self.arrangement!r}; allowed: {ARRANGEMENTS}")
        lo, hi = ARRANGEMENT_MEMBERS[self.arrangement]
        if not lo <= len(self.members) <= hi or not all(self.members):
            raise ValueError(
                f"Arrange.members: {len(self.members)} members for a {self.arrangement}; need {lo} to {hi}, "
                "each with candidates"
            )

    def _judge(self, scene: SceneState) -> Verdict:
        detail = "no choice of members"
        for choice in itertools.islice(itertools.product(*self.members), 4096):  # rooms hold <= ~20 objects
            if len(set(choice)) < len(choice):
                continue
            objs = [entity(scene, k) for k in choice]
            if any(o.held_by is not None for o in objs):
                detail = "a member is held"
                continue
            ok, detail = shape_fit(self.arrangement, objs)
            if ok:
                return won(f"{', '.join(choice)} {self.arrangement.replace('_', ' ')} ({detail})")
        return pending(f"no {self.arrangement.replace('_', ' ')} yet ({detail})")
