"""The two description games a program can judge from the solver's words: say what you see, describe location.

Both are answered in words, as the questions of `sim.tasks.probes` are: the episode ends on the solver's first utterance after
the instruction and is judged on the scene in which that utterance first appears (its view then, where
things are then), so call `check` on every step. The words are read by `sim.description_words`, which the
scripted solver also speaks with. The rules and their tolerances are ours (the paper judged these games by
human raters); the 2-minute limit is the paper's episode limit, as for the other language games.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from sim.description_words import Named, named_things, stated_relations
from sim.relations import NEAR_M, REST_TOLERANCE_M, distance_to, entity, is_under, rests_on, rests_on_object
from sim.scene import Landmark, SceneFurniture, SceneObject, SceneState
from sim.tasks.base import Task, Verdict, lost, pending, solver_answer, won

SHELF_REACH_M = 0.75
"""On a wall shelf: the object's centre within this of the board's centre on the floor plane (boards are
0.8-1.4 m wide, `sim.sampling`; ours)."""


def _short(text: str) -> str:
    return text if len(text) <= 60 else text[:57] + "..."  # reasons stay one short line


def _fits(named: Named, e) -> bool:
    if isinstance(e, Landmark):
        return named.category == "landmark" and named.type == e.kind
    return named.category != "landmark" and e.type == named.type and named.colour in (None, e.colour)


def _present(scene: SceneState, named: Named) -> list:
    pool = {"object": scene.objects, "furniture": scene.furniture, "landmark": scene.landmarks}
    return [e for e in pool[named.category] if _fits(named, e)]


def _describe(named: Named) -> str:
    return " ".join(w for w in (named.colour, named.type) if w)


@dataclass(frozen=True, kw_only=True)
class SayWhatYouSee(Task):
    """Say what you see: the answer names at least one object or furniture item in the solver's view when it
    is said (`SceneAvatar.visible`, `visible_furniture`: unoccluded things in frame), and nothing absent
    from the room. A name with a colour must match in both (a "red duck" is not a blue one); doors,
    windows and wall shelves may be named but do not count as seen (the view does not list them)."""

    name: ClassVar[str] = "say_what_you_see"

    def _judge(self, scene: SceneState) -> Verdict:
        text = solver_answer(self, scene)
        if text is None:
            return pending("no answer yet")
        things = named_things(text)
        absent = [t for t in things if not _present(scene, t)]
        if absent:
            return lost(f"answered {_short(text)!r}: no {_describe(absent[0])} in the room")
        solver = scene.avatars["solver"]
        in_view = [scene.objects[i] for i in solver.visible]
        in_view += [scene.furniture[i] for i in solver.visible_furniture]
        seen = [t for t in things if t.category != "landmark" and any(_fits(t, e) for e in in_view)]
        if not seen:
            named = ", ".join(_describe(t) for t in things) or "nothing"
            return lost(f"answered {_short(text)!r}: names {named}, none of it in view")
        return won(f"answered {_short(text)!r}: {_describe(seen[0])} in view")


def relation_holds(scene: SceneState, relation: str, key: str, e) -> bool:
    """Returns whether object `key` is `relation` ("on", "in", "under", "near") landmark entity `e`."""
    o = entity(scene, key)
    if not isinstance(o, SceneObject) or getattr(e, "key", None) == key:
        return False
    if relation == "near":
        return distance_to(scene, o.centre_m[0], o.centre_m[1], e.key) <= NEAR_M
    if relation in ("on", "in"):
        if isinstance(e, SceneFurniture):
            return rests_on(o, e)
        if isinstance(e, SceneObject):
            return relation == "on" and rests_on_object(o, e)
        if isinstance(e, Landmark) and e.kind == "shelf":
            board_top = e.pos_m[2] + 0.02  # `Landmark.pos_m` is the board's middle; boards are 4 cm thick
            over = math.hypot(o.centre_m[0] - e.pos_m[0], o.centre_m[1] - e.pos_m[1]) <= SHELF_REACH_M
            return over and abs(o.aabb_min_m[2] - board_top) <= REST_TOLERANCE_M and o.held_by is None
        return False
    return relation == "under" and isinstance(e, SceneFurniture) and is_under(o, e)


@dataclass(frozen=True, kw_only=True)
class DescribeLocation(Task):
    """Describe where X is: the answer states at least one relation to a named landmark that holds for an X,
    and every relation it states holds for that X. Landmarks: any object, furniture item, door, window or
    wall shelf the words name (any match of them counts). Relations (ours, as `sim.relations` reads them
    for "the duck on the table"): on/in a furniture surface or container, on another object or a wall
    shelf's board (`SHELF_REACH_M`), under furniture, near/next to/beside/close to/by within 1 m."""

    targets: tuple[str, ...]
    """Keys of the objects that count as X."""

    name: ClassVar[str] = "describe_location"

    def _judge(self, scene: SceneState) -> Verdict:
        text = solver_answer(self, scene)
        if text is None:
            return pending("no answer yet")
        stated = stated_relations(text)
        if not stated:
            return lost(f"answered {_short(text)!r}: states no relation to a named thing")
        for key in self.targets:
            if all(any(relation_holds(scene, r, key, e) for e in _present(scene, t)) for r, t in stated):
                return won(f"answered {_short(text)!r}: true of {key}")
        r, t = stated[0]
        return lost(
            f"answered {_short(text)!r}: X is not {r} a {_describe(t)} (or another relation is false)"
        )


DESCRIBE_NEAR_M = 0.8
"""How close a landmark must be for `true_relation` to offer "near" (inside the judge's 1 m, so a nudge
while looking does not make the statement false)."""


def true_relation(scene: SceneState, key: str):
    """Returns a (relation, entity) that holds for object `key` (what it rests on or in, what it is under,
    else the nearest thing within `DESCRIBE_NEAR_M`), or None when nothing is close enough to describe."""
    o = entity(scene, key)
    for f in scene.furniture:
        if rests_on(o, f):
            return ("in" if f.container else "on"), f
        if is_under(o, f):
            return "under", f
    for other in scene.objects:
        if other.index != o.index and rests_on_object(o, other):
            return "on", other
    for lm in scene.landmarks:
        if lm.kind == "shelf" and relation_holds(scene, "on", key, lm):
            return "on", lm
    candidates = [e for e in (*scene.furniture, *scene.landmarks, *scene.objects) if e.key != key]
    if not candidates:
        return None
    d, e = min(
        ((distance_to(scene, o.centre_m[0], o.centre_m[1], e.key), e) for e in candidates), key=lambda t: t[0]
    )
    return ("near", e) if d <= DESCRIBE_NEAR_M else None
