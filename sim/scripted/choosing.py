"""What a scripted setter asks for: an `Instruction` grounded in things it has actually seen.

Each prompt is played as itself: it maps to one instruction kind (`sim.prompts.PROMPT_KINDS`), and `choose`
returns None when what was seen holds no such game (the setter then looks further; it never asks for another
game instead). References name the type, and the colour when the modifier asks for colours or the type
alone would be ambiguous.
"""

from __future__ import annotations

import math

import numpy as np

from sim.catalogue import FURNITURE, OBJECT_COLOURS, SMALL_OBJECTS
from sim.instructions import ARRANGEMENT_MEMBERS, ARRANGEMENTS, RELATIONS, STEP_KINDS, Instruction, Ref
from sim.prompts import PROMPT_KINDS
from sim.relations import NEAR_M, distance_to, entity, matches, rests_on
from sim.scene import SceneState
from sim.scripted.placing import floor_free
from sim.tasks.arrangements import shape_fit
from sim.tasks.descriptions import true_relation

LEGACY_FALLBACK_KINDS = ("go", "lift", "position", "bring", "put_on", "touch", "colour", "existence", "count")
"""The order the setter once shuffled to play another game in a prompt's place. It no longer substitutes,
but still draws that shuffle so that episodes of the earlier games replay identically (same seed, same
words): training recipes depend on those episodes."""
FLOOR_Z_M = 0.05
"""Push object: an X whose bottom is at most this high stands on the floor (what the solver can push)."""
UNDER_FURNITURE = {"dining table": 0.5}
"""Furniture with open space below its top, and the tallest object that fits under it (metres). Chairs and
beds are left out: the solver gets objects under them about half the time (the legs and the low frame
catch them)."""
FORBIDDEN_BY_MODIFIER = {"not bed, door, or window": frozenset({"bed", "door", "window"})}


STAND_M = 1.2
"""Where the solver stands for "stand behind me" and the like (`ScriptedSolver`), for `_standable`."""


def _standable(scene: SceneState, relation: str | None) -> bool:
    """Returns whether the floor 1.2 m from the setter in a direction of its own frame is free to stand on."""
    setter = scene.avatars["setter"]
    if relation in (None, "near"):
        return True
    angle = (
        setter.yaw_rad
        + {"in_front_of": 0.0, "left_of": math.pi / 2, "behind": math.pi, "right_of": -math.pi / 2}[relation]
    )
    x, y = setter.pos_m[0] + STAND_M * math.cos(angle), setter.pos_m[1] + STAND_M * math.sin(angle)
    return floor_free(scene, x, y, 0.45)


def kind_of(prompt_or_kind: str) -> str:
    """Returns the instruction kind a prompt asks for (a kind passes through)."""
    if prompt_or_kind in PROMPT_KINDS:
        return PROMPT_KINDS[prompt_or_kind]
    return prompt_or_kind


def everything(scene: SceneState) -> dict[str, set[int]]:
    """Returns a `seen` that holds the whole room (to ask whether a room can host a game at all)."""
    return {
        "object": set(range(len(scene.objects))),
        "furniture": set(range(len(scene.furniture))),
        "landmark": set(range(len(scene.landmarks))),
    }


def feasible(prompt_or_kind: str, scene: SceneState, modifier: str | None = None) -> bool:
    """Returns whether a room can host a game of a prompt at all (as if the setter had seen all of it)."""
    kind = kind_of(prompt_or_kind)
    return choose(kind, scene, everything(scene), modifier, np.random.default_rng(0)) is not None


def choose(
    kind: str,
    scene: SceneState,
    seen: dict[str, set[int]],
    modifier: str | None,
    rng: np.random.Generator,
) -> Instruction | None:
    """Returns an instruction of `kind` mentioning only seen things (`seen` per category), or None."""
    banned = FORBIDDEN_BY_MODIFIER.get(modifier or "", frozenset())
    objects = [scene.objects[i] for i in sorted(seen["object"]) if scene.objects[i].held_by is None]
    furniture = [
        scene.furniture[i] for i in sorted(seen["furniture"]) if scene.furniture[i].type not in banned
    ]
    landmarks = [
        scene.landmarks[i] for i in sorted(seen["landmark"]) if scene.landmarks[i].kind not in banned
    ]
    by_colour = modifier in ("refer to objects by colour", "refer to location by colour")
    pick = lambda items: items[int(rng.integers(len(items)))] if items else None  # noqa: E731

    def ref(e, category: str, colour: bool = by_colour) -> Ref:
        plain = Ref(category, e.type)
        if colour or (len(matches(plain, scene)) > 1 and rng.random() < 0.7):
            return Ref(category, e.type, e.colour)
        return plain

    if kind == "go":
        choices = [("object", o) for o in objects] + [("furniture", f) for f in furniture]
        choices += [("landmark", lm) for lm in landmarks]
        if not choices:
            return None
        category, e = choices[int(rng.integers(len(choices)))]
        target = Ref("landmark", e.kind) if category == "landmark" else ref(e, category)
        return Instruction("go", target=target)
    if kind in ("lift", "bring"):
        o = pick(objects)
        return None if o is None else Instruction(kind, target=ref(o, "object"))
    if kind in ("position", "touch"):
        pairs = [(x, y, "object") for x in objects for y in objects if x.index != y.index]
        pairs += [(x, f, "furniture") for x in objects for f in furniture]
        if kind == "position":
            pairs = [(x, y, c) for x, y, c in pairs if distance_to(scene, *x.centre_m[:2], y.key) > NEAR_M]
        if not pairs:
            return None
        x, y, c = pairs[int(rng.integers(len(pairs)))]
        return Instruction(kind, target=ref(x, "object"), reference=ref(y, c))
    if kind == "put_on":
        supports = [f for f in furniture if f.surfaces and f.type != "book case"]
        pairs = [(x, f) for x in objects for f in supports if not rests_on(x, f)]
        if not pairs:
            return None
        x, f = pairs[int(rng.integers(len(pairs)))]
        return Instruction("put_on", target=ref(x, "object"), reference=ref(f, "furniture"))
    if kind == "put_under":
        pairs = [
            (o, f)
            for f in furniture
            for o in objects
            if o.aabb_max_m[2] - o.aabb_min_m[2] < UNDER_FURNITURE.get(f.type, 0.0)
        ]
        if not pairs:
            return None
        o, f = pairs[int(rng.integers(len(pairs)))]
        return Instruction("put_under", target=ref(o, "object"), reference=ref(f, "furniture"))
    if kind == "row":
        if len(objects) < 3:
            return None
        chosen = [objects[i] for i in rng.choice(len(objects), size=3, replace=False)]
        return Instruction("row", members=tuple(Ref("object", o.type, o.colour) for o in chosen))
    if kind == "position_yourself":
        return Instruction("position_yourself", relation=str(rng.choice(RELATIONS)))
    if kind == "colour":
        # Ask only about a thing whose every match has one colour, so the question has one answer.
        choices = [("object", o) for o in objects] + [("furniture", f) for f in furniture]
        choices = [
            (c, e)
            for c, e in choices
            if len({entity(scene, k).colour for k in matches(Ref(c, e.type), scene)}) == 1
        ]
        if not choices:
            return None
        category, e = choices[int(rng.integers(len(choices)))]
        return Instruction("colour", target=Ref(category, e.type))
    if kind == "existence":
        if rng.random() < 0.5:  # balanced yes / no (paper, "Ask about Existence")
            choices = [("object", o) for o in objects] + [("furniture", f) for f in furniture]
            if not choices:
                return None
            category, e = choices[int(rng.integers(len(choices)))]
            return Instruction("existence", target=ref(e, category))
        present = {(o.type, o.colour) for o in scene.objects} | {(f.type, f.colour) for f in scene.furniture}
        for _ in range(50):
            category = "object" if rng.random() < 0.7 else "furniture"
            type_ = str(rng.choice(SMALL_OBJECTS if category == "object" else FURNITURE))
            if type_ in banned:
                continue
            colour = str(rng.choice(OBJECT_COLOURS)) if by_colour or rng.random() < 0.5 else None
            if not any(t == type_ and colour in (None, c) for t, c in present):
                return Instruction("existence", target=Ref(category, type_, colour))
        return None
    if kind == "count":
        choices = [("object", o) for o in objects] + [("furniture", f) for f in furniture]
        if not choices:
            return None
        category, e = choices[int(rng.integers(len(choices)))]
        if category == "object" and by_colour:
            return Instruction("count", target=Ref("object", None, e.colour))
        return Instruction("count", target=Ref(category, e.type))
    if kind in ("push", "arrange", "say_what_you_see", "describe_location", "two_in_a_row", "freestyle"):
        return _choose_more(kind, scene, seen, modifier, rng, objects, ref)
    raise ValueError(f"choose kind: {kind!r}; allowed: {sorted(set(PROMPT_KINDS.values()))}")


def _choose_more(kind, scene, seen, modifier, rng, objects, ref) -> Instruction | None:
    """Returns an instruction of one of the games added after the first twelve (their draws are their own,
    so the older games' episodes stay as they were)."""
    if kind == "say_what_you_see":
        return Instruction("say_what_you_see")
    if kind == "freestyle":
        if not objects:
            return None
        return Instruction("freestyle", target=ref(objects[int(rng.integers(len(objects)))], "object"))
    if kind == "push":
        floor = [o for o in objects if o.aabb_min_m[2] <= FLOOR_Z_M]
        if not floor or len(scene.objects) < 2:
            return None
        x = floor[int(rng.integers(len(floor)))]
        tools = [o for o in objects if o.index != x.index]
        if tools and rng.random() < 0.5:
            y = tools[int(rng.integers(len(tools)))]
            return Instruction("push", target=ref(x, "object"), reference=ref(y, "object"))
        return Instruction("push", target=ref(x, "object"))
    if kind == "arrange":
        shapes = [a for a in ARRANGEMENTS if ARRANGEMENT_MEMBERS[a][0] <= len(objects)]
        if not shapes:
            return None
        shape = shapes[int(rng.integers(len(shapes)))]
        lo, hi = ARRANGEMENT_MEMBERS[shape]
        n = int(rng.integers(lo, min(hi, len(objects)) + 1))
        for _ in range(10):  # a group already in the shape asks for nothing
            chosen = [objects[i] for i in rng.choice(len(objects), size=n, replace=False)]
            if not shape_fit(shape, chosen)[0]:
                members = tuple(Ref("object", o.type, o.colour) for o in chosen)
                return Instruction("arrange", members=members, arrangement=shape)
        return None
    if kind == "describe_location":
        located = [o for o in objects if true_relation(scene, o.key) is not None]
        if not located:
            return None
        o = located[int(rng.integers(len(located)))]
        others = {e.colour for e in scene.objects if e.type == o.type and e.colour != o.colour}
        if modifier == "use negation words" and others:
            return Instruction(
                "describe_location", target=Ref("object", o.type, not_colour=sorted(others)[0])
            )
        return Instruction("describe_location", target=ref(o, "object"))
    if kind == "two_in_a_row":
        order = [STEP_KINDS[i] for i in rng.permutation(len(STEP_KINDS))]
        steps: list[Instruction] = []
        for step_kind in order:
            if steps and step_kind in ("lift", steps[0].kind):
                continue  # lift second would lose at once to what the first part left in hand (Lift's rule)
            step = choose(step_kind, scene, seen, modifier, rng)
            if step is not None and (step.kind != "position_yourself" or _standable(scene, step.relation)):
                steps.append(step)
            if len(steps) == 2:
                return Instruction("two_in_a_row", steps=tuple(steps))
        return None
    raise ValueError(f"choose kind: {kind!r}")
