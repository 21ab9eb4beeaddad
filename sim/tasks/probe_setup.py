"""`make_probe`: a room and task for one of the six scripted probes, well-posed by construction.

Each setup starts from `sample_room_from(rng)` and changes the room as little as the probe needs (paper,
appendix "Scripted Probe Tasks" and "Colour-Object Generalisation"); the task itself comes from `task_for`
on the finished room, so the answer key is computed, never assumed. A room the setup cannot fix is dropped
and another drawn from the same generator, which keeps everything a pure function of the generator.

Every setup keeps `sim.sampling.HELD_OUT_PAIRS` (the orange duck) out of its room, as the sampler does,
except the held-out variant, which adds or recolours exactly the pair it holds out (`_allowing`).

Choices the paper leaves open (module constants below): how often X is furniture or a landmark; the
count distribution (the paper: zero, one and two most frequent); Go never picks a target already within
1 m of the solver; the furniture type "shelf" is never asked about (it reads like the wall shelves).
"""

from __future__ import annotations

import numpy as np

from sim.catalogue import FURNITURE, OBJECT_COLOURS, SMALL_OBJECTS
from sim.instructions import Instruction, Ref
from sim.relations import NEAR_M, distance_to, matches
from sim.room_scene import scene_of_room
from sim.room_spec import RoomSpec
from sim.sampling import HELD_OUT_PAIRS, colours_for, sample_room_from
from sim.tasks.base import CONTROL_HZ, MAX_DELAY_S, Task
from sim.tasks.builder import task_for
from sim.tasks.placement import add_object, move_object, recolour_object, remove_objects

PROBE_KINDS = ("colour", "existence", "count", "go", "lift", "position")
"""The paper's six probes, in its table's column order."""
HELD_OUT_KINDS = ("lift", "colour", "position", "go")
"""Probes with a held-out colour-object variant (paper, appendix "Colour-Object Generalisation")."""
QUESTION_FURNITURE_SHARE = 0.25
"""Colour / Existence / Count: chance that X is a furniture type rather than an object type."""
POSITION_FURNITURE_SHARE = 0.5
"""Position: chance that Y is a furniture type rather than an object type."""
COUNT_WEIGHTS = (0.2, 0.25, 0.2, 0.15, 0.1, 0.1)
"""Count: chance of each answer 0-5 for object types (furniture counts are what the room has)."""
CLEARANCE_M = 0.1
"""Position and Go start this much further than 1 m apart, so settling cannot make them near."""
ASKABLE_FURNITURE = tuple(t for t in FURNITURE if t != "shelf")
"""Furniture types probes name ("shelf" would be ambiguous with the wall shelves)."""
_MAX_ROOMS = 100


def make_probe(
    kind: str,
    rng: np.random.Generator,
    held_out: tuple[str, str] | None = None,
    *,
    control_hz: int = CONTROL_HZ,
) -> tuple[RoomSpec, Task]:
    """Returns (room, task) for a probe kind, drawn from `rng`.

    `held_out=(colour, type)` (e.g. `("orange", "rubber duck")`) makes the colour-object variant: Lift / Go
    / Position name a `colour type` with a differently coloured `type` as distractor; Colour asks about the
    room's single `type`, which has that colour. The delay before the instruction is drawn uniformly from
    0-10 s (in steps at `control_hz`).
    """
    if kind not in PROBE_KINDS:
        raise ValueError(f"make_probe kind: {kind!r}; allowed: {PROBE_KINDS}")
    if held_out is not None:
        if kind not in HELD_OUT_KINDS:
            raise ValueError(
                f"make_probe held_out: {kind} has no held-out variant; allowed: {HELD_OUT_KINDS}"
            )
        if (
            not isinstance(held_out, tuple)
            or len(held_out) != 2
            or held_out[0] not in OBJECT_COLOURS
            or held_out[1] not in SMALL_OBJECTS
        ):
            raise ValueError(
                f"make_probe held_out: {held_out!r}; need (colour, object type), e.g. ('orange', 'rubber duck')"
            )
    setup = _SETUPS[kind]
    for _ in range(_MAX_ROOMS):
        built = setup(sample_room_from(rng), rng, held_out)
        if built is None:
            continue
        room, instruction = built
        delay = int(rng.integers(0, round(MAX_DELAY_S * control_hz) + 1))
        return room, task_for(room, instruction, delay_steps=delay, control_hz=control_hz)
    raise RuntimeError(f"make_probe: no well-posed {kind} room in {_MAX_ROOMS} draws (held_out={held_out})")


def _pick(rng: np.random.Generator, options) -> str:
    options = sorted(set(options))
    return options[int(rng.integers(len(options)))]


def _indices(
    room: RoomSpec, type_: str, colour: str | None = None, not_colour: str | None = None
) -> list[int]:
    return [
        i
        for i, o in enumerate(room.objects)
        if o.type == type_ and colour in (None, o.colour) and (not_colour is None or o.colour != not_colour)
    ]


def _allowing(held_out: tuple[str, str]) -> tuple[tuple[str, str], ...]:
    """Returns the default exclusion less the pair a held-out probe puts in its room on purpose."""
    return tuple(p for p in HELD_OUT_PAIRS if p != held_out)


def _with_held_out(room: RoomSpec, rng: np.random.Generator, held_out) -> RoomSpec | None:
    """Returns the room with at least one `colour type` and one `type` of another colour."""
    colour, type_ = held_out
    if not _indices(room, type_, colour):
        others = _indices(room, type_, not_colour=colour)
        if len(others) >= 2:
            room = recolour_object(
                room, others[int(rng.integers(len(others)))], colour, exclude=_allowing(held_out)
            )
        else:
            room = add_object(room, rng, type_, colour, exclude=_allowing(held_out))
    if room is not None and not _indices(room, type_, not_colour=colour):
        # The distractor is an ordinary object: no held-out colour of its type either.
        room = add_object(room, rng, type_, _pick(rng, set(colours_for(type_)) - {colour}))
    return room


def _setup_go(room, rng, held_out):
    scene = scene_of_room(room)
    x, y = room.avatars["solver"].pos_m

    def far(ref: Ref) -> bool:
        keys = matches(ref, scene)
        return bool(keys) and all(distance_to(scene, x, y, k) > NEAR_M + CLEARANCE_M for k in keys)

    if held_out is not None:
        room = _with_held_out(room, rng, held_out)
        ref = Ref("object", held_out[1], colour=held_out[0])
        if room is None:
            return None
        scene = scene_of_room(room)
        return (room, Instruction("go", target=ref)) if far(ref) else None
    shelf_furniture = any(f.type == "shelf" for f in room.furniture)
    by_category = {
        "object": [Ref("object", t) for t in {o.type for o in room.objects}],
        "furniture": [Ref("furniture", t) for t in {f.type for f in room.furniture} if t != "shelf"],
        "landmark": [
            Ref("landmark", k)
            for k in {f.kind for f in room.features}
            if not (k == "shelf" and shelf_furniture)
        ],
    }
    category = ("object", "furniture", "landmark")[int(rng.integers(3))]
    refs = sorted((r for r in by_category[category] if far(r)), key=lambda r: r.type)
    if not refs:
        return None
    return room, Instruction("go", target=refs[int(rng.integers(len(refs)))])


def _setup_lift(room, rng, held_out):
    if held_out is not None:
        room = _with_held_out(room, rng, held_out)
        return (
            None
            if room is None
            else (room, Instruction("lift", target=Ref("object", held_out[1], held_out[0])))
        )
    return room, Instruction("lift", target=Ref("object", _pick(rng, (o.type for o in room.objects))))


def _setup_position(room, rng, held_out):
    if held_out is not None:
        room = _with_held_out(room, rng, held_out)
        if room is None:
            return None
        x_ref = Ref("object", held_out[1], held_out[0])
    else:
        x_ref = Ref("object", _pick(rng, (o.type for o in room.objects)))
    if rng.random() < POSITION_FURNITURE_SHARE:
        category, pool = "furniture", {f.type for f in room.furniture} - {"shelf"}
    else:
        category, pool = "object", {o.type for o in room.objects} - {x_ref.type}
    if not pool:
        return None
    y_ref = Ref(category, _pick(rng, pool))
    scene = scene_of_room(room)
    ys = matches(y_ref, scene)

    def clear(x: float, y: float) -> bool:
        return all(distance_to(scene, x, y, k) > NEAR_M + CLEARANCE_M for k in ys)

    for key in matches(x_ref, scene):
        i = int(key.split(":")[1])
        c = scene.objects[i].centre_m
        if not clear(c[0], c[1]):
            room = move_object(room, rng, i, allowed=clear)
            if room is None:
                return None
    return room, Instruction("position", target=x_ref, reference=y_ref)


def _question_category(rng: np.random.Generator) -> str:
    return "furniture" if rng.random() < QUESTION_FURNITURE_SHARE else "object"


def _setup_colour(room, rng, held_out):
    if held_out is not None:
        colour, type_ = held_out
        same = _indices(room, type_)
        if same:
            keep = same[int(rng.integers(len(same)))]
            recoloured = recolour_object(room, keep, colour, exclude=_allowing(held_out))
            room = remove_objects(recoloured, [i for i in same if i != keep])
        else:
            room = add_object(room, rng, type_, colour, exclude=_allowing(held_out))
        return None if room is None else (room, Instruction("colour", target=Ref("object", type_)))
    if _question_category(rng) == "furniture":
        types = [f.type for f in room.furniture]
        single = {t for t in types if types.count(t) == 1 and t != "shelf"}
        if single:
            return room, Instruction("colour", target=Ref("furniture", _pick(rng, single)))
    type_ = _pick(rng, (o.type for o in room.objects))
    same = _indices(room, type_)
    keep = same[int(rng.integers(len(same)))]
    room = remove_objects(room, [i for i in same if i != keep])
    return room, Instruction("colour", target=Ref("object", type_))


def _setup_existence(room, rng, held_out):
    answer = bool(rng.random() < 0.5)  # balanced yes/no (paper, appendix "Scripted Probe Tasks")
    category = _question_category(rng)
    present = {f.type for f in room.furniture} - {"shelf"}
    if category == "furniture" and (present if answer else set(ASKABLE_FURNITURE) - present):
        pool = present if answer else set(ASKABLE_FURNITURE) - present
    else:  # objects always offer both answers (a room holds at most 12 of the 23 types)
        category, present = "object", {o.type for o in room.objects}
        pool = present if answer else set(SMALL_OBJECTS) - present
    return room, Instruction("existence", target=Ref(category, _pick(rng, pool)))


def _setup_count(room, rng, held_out):
    if _question_category(rng) == "furniture":
        return room, Instruction("count", target=Ref("furniture", _pick(rng, ASKABLE_FURNITURE)))
    type_ = _pick(rng, SMALL_OBJECTS)
    want = int(rng.choice(len(COUNT_WEIGHTS), p=COUNT_WEIGHTS))
    have = _indices(room, type_)
    if len(have) > want:
        drop = rng.choice(len(have), size=len(have) - want, replace=False)
        room = remove_objects(room, [have[int(j)] for j in drop])
    for _ in range(want - len(have)):
        # Only the type's allowed colours, so Count never makes an orange duck (the set is all ten colours,
        # and the draw the old one, for every other type).
        room = add_object(room, rng, type_, _pick(rng, colours_for(type_)))
        if room is None:
            return None
    return room, Instruction("count", target=Ref("object", type_))


_SETUPS = {
    "go": _setup_go,
    "lift": _setup_lift,
    "position": _setup_position,
    "colour": _setup_colour,
    "existence": _setup_existence,
    "count": _setup_count,
}
