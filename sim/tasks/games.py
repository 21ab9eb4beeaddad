"""Language games beyond the probes whose success a program can judge (appendix "Language Games").

Each rule is our reading of the words (the paper judged these games by human raters); the numbers are
module constants so players and tests share them.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from sim.relations import NEAR_M, entity, is_near, is_under, rests_on, rests_on_object
from sim.scene import SceneFurniture, SceneObject, SceneState
from sim.tasks.base import Task, Verdict, lost, pending, won

ROW_MAX_OFFSET_M = 0.15
"""Make a row: no member's centre further than this from the best-fit line through them."""
ROW_MIN_SPREAD_M = 0.5
"""Make a row: the members must span at least this along the line (a heap is not a row)."""
PUSH_MIN_DISTANCE_M = 0.3
"""Push object: how far (floor plane, its centre) X must be from where it stood when asked (ours)."""
RELATIVE_MAX_M = 2.0
"""Position yourself in front of / behind / left / right of the setter: at most this far from it."""
RELATIVE_HALF_ANGLE_RAD = math.pi / 4
"""... and within this angle of the direction named, in the setter's frame (a 90 degree sector)."""


@dataclass(frozen=True, kw_only=True)
class Bring(Task):
    """Bring me the X: an X within 1 m of the setter, held or put down."""

    targets: tuple[str, ...]
    """Keys of the objects that count as X."""
    radius_m: float = NEAR_M
    """How close an X's centre must be to the setter."""

    name: ClassVar[str] = "bring"

    def _judge(self, scene: SceneState) -> Verdict:
        for key in self.targets:
            if is_near(scene, key, "setter", self.radius_m):
                return won(f"{key} within {self.radius_m:g} m of the setter")
        return pending("no X near the setter")


def _rests(obj: SceneObject, support) -> bool:
    if isinstance(support, SceneFurniture):
        return rests_on(obj, support)
    return isinstance(support, SceneObject) and rests_on_object(obj, support)


@dataclass(frozen=True, kw_only=True)
class PutOn(Task):
    """Put the X on the Y: an X resting, let go, on a resting surface of furniture Y (in it, for a
    container; any board of a book case) or on top of object Y (`sim.relations.rests_on`)."""

    targets: tuple[str, ...]
    """Keys of the objects that count as X."""
    supports: tuple[str, ...]
    """Keys of the furniture or objects that count as Y."""

    name: ClassVar[str] = "put_on"

    def _judge(self, scene: SceneState) -> Verdict:
        for x, y in itertools.product(self.targets, self.supports):
            if x != y and _rests(entity(scene, x), entity(scene, y)):
                return won(f"{x} rests on {y}")
        return pending("no X on a Y")


@dataclass(frozen=True, kw_only=True)
class PutUnder(Task):
    """Put the X under the Y: an X beneath furniture Y, inside its footprint and below its lowest surface."""

    targets: tuple[str, ...]
    """Keys of the objects that count as X."""
    supports: tuple[str, ...]
    """Keys of the furniture that count as Y."""

    name: ClassVar[str] = "put_under"

    def _judge(self, scene: SceneState) -> Verdict:
        for x, y in itertools.product(self.targets, self.supports):
            if is_under(entity(scene, x), entity(scene, y)):
                return won(f"{x} is under {y}")
        return pending("no X under a Y")


@dataclass(frozen=True, kw_only=True)
class Touch(Task):
    """Touch the Y with the X: the solver holds an X and it is in contact with a Y (`scene.contacts`)."""

    targets: tuple[str, ...]
    """Keys of the objects that count as X."""
    references: tuple[str, ...]
    """Keys of what counts as Y (objects, furniture, shelves: anything `scene.contacts` names)."""

    name: ClassVar[str] = "touch"

    def _judge(self, scene: SceneState) -> Verdict:
        held = scene.avatars["solver"].held
        key = f"object:{held}"
        if held < 0 or key not in self.targets:
            return pending("solver holds no X")
        for y in self.references:
            if scene.touching(key, y):
                return won(f"held {key} touches {y}")
        return pending(f"held {key} touches no Y")


@dataclass(frozen=True, kw_only=True)
class Push(Task):
    """Push the X (with the Y): an X at least 0.3 m (floor plane) from where it stood at the instruction and,
    at that step, touching an object the solver holds: the prompt's "using another object" (any held object,
    or a Y when one is named). We judge the contact with the held object, not with the solver's body: a
    body push or a kick is not the game. Holding an X at any step loses, so call `check` on every step."""

    targets: tuple[str, ...]
    """Keys of the objects that count as X."""
    starts_m: tuple[tuple[float, float], ...]
    """Where each X's centre stood on the floor plane when asked, in `targets` order."""
    tools: tuple[str, ...] = ()
    """Keys of the objects that count as Y; empty: any object other than an X."""
    min_distance_m: float = PUSH_MIN_DISTANCE_M
    """How far an X must have moved."""

    name: ClassVar[str] = "push"

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.targets or len(self.starts_m) != len(self.targets):
            raise ValueError(
                f"Push.starts_m: {len(self.starts_m)} starts for {len(self.targets)} targets; need one per X"
            )

    def _judge(self, scene: SceneState) -> Verdict:
        held = scene.avatars["solver"].held
        tool = f"object:{held}"
        if tool in self.targets:
            return lost(f"solver picked up {tool}: an X is pushed, not carried")
        moved = [
            (math.hypot(entity(scene, k).centre_m[0] - x, entity(scene, k).centre_m[1] - y), k)
            for k, (x, y) in zip(self.targets, self.starts_m, strict=True)
        ]
        best = max(moved)
        if held < 0 or (self.tools and tool not in self.tools):
            return pending(f"solver holds no {'Y' if self.tools else 'object'} (X moved {best[0]:.2f} m)")
        for d, key in moved:
            if d >= self.min_distance_m and scene.touching(key, tool):
                return won(f"{key} pushed {d:.2f} m with {tool}")
        return pending(f"{best[1]} moved {best[0]:.2f} m")


def row_fit(points: np.ndarray) -> tuple[float, float]:
    """Returns (largest distance to the best-fit line, spread along it) of floor points (N, 2)."""
    centred = points - points.mean(axis=0)
    # The best-fit line (total least squares) runs along the first principal axis.
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    along, across = centred @ vt[0], centred @ np.array([-vt[0][1], vt[0][0]])
    return float(np.abs(across).max()), float(along.max() - along.min())


@dataclass(frozen=True, kw_only=True)
class Row(Task):
    """Make a row of the X, Y and Z: one distinct object per member, none held, their centres within
    0.15 m of one straight line and spanning at least 0.5 m along it."""

    members: tuple[tuple[str, ...], ...]
    """Per named member, the keys of the objects that count as it (3 or more members)."""
    max_offset_m: float = ROW_MAX_OFFSET_M
    """Largest distance of a centre from the best-fit line."""
    min_spread_m: float = ROW_MIN_SPREAD_M
    """Shortest extent of the row along its line."""

    name: ClassVar[str] = "row"

    def __post_init__(self) -> None:
        super().__post_init__()
        if len(self.members) < 3 or not all(self.members):
            raise ValueError(f"Row.members: {self.members!r}; need 3 or more members, each with candidates")

    def _judge(self, scene: SceneState) -> Verdict:
        best = math.inf
        for choice in itertools.islice(itertools.product(*self.members), 4096):  # rooms hold <= ~20 objects
            if len(set(choice)) < len(choice):
                continue
            objs = [entity(scene, k) for k in choice]
            if any(o.held_by is not None for o in objs):
                continue
            offset, spread = row_fit(np.array([o.centre_m[:2] for o in objs]))
            if offset <= self.max_offset_m and spread >= self.min_spread_m:
                return won(f"{', '.join(choice)} in a row (offset {offset:.2f} m, spread {spread:.2f} m)")
            best = min(best, offset)
        return pending(f"no row yet (best offset {best:.2f} m)")


@dataclass(frozen=True, kw_only=True)
class PositionYourself(Task):
    """Stand near / in front of / behind / left of / right of me: the solver relative to the setter, in the
    setter's frame. Near: within 1 m. The others: within 2 m and inside the 90 degree sector centred on
    that direction (in front = where the setter faces)."""

    relation: str
    """One of `sim.instructions.RELATIONS`."""

    name: ClassVar[str] = "position_yourself"

    def _judge(self, scene: SceneState) -> Verdict:
        setter, solver = scene.avatars["setter"], scene.avatars["solver"]
        dx, dy = solver.pos_m[0] - setter.pos_m[0], solver.pos_m[1] - setter.pos_m[1]
        d = math.hypot(dx, dy)
        if self.relation == "near":
            ok = d <= NEAR_M
            return won(f"solver {d:.2f} m from the setter") if ok else pending(f"solver {d:.2f} m away")
        direction = {"in_front_of": 0.0, "left_of": math.pi / 2, "behind": math.pi, "right_of": -math.pi / 2}
        bearing = math.atan2(dy, dx) - setter.yaw_rad - direction[self.relation]
        off = abs(math.atan2(math.sin(bearing), math.cos(bearing)))
        where = f"solver {d:.2f} m away, {math.degrees(off):.0f} deg off {self.relation}"
        if d <= RELATIVE_MAX_M and off <= RELATIVE_HALF_ANGLE_RAD:
            return won(where)
        return pending(where)
