"""`task_for`: the judge of any `Instruction` in a given room (what a scripted setter's request means)."""

from __future__ import annotations

from sim.instructions import ARRANGEMENT_MEMBERS, Instruction, Ref
from sim.relations import entity, matches
from sim.room_scene import scene_of_room
from sim.room_spec import RoomSpec
from sim.scene import SceneState
from sim.tasks.arrangements import Arrange
from sim.tasks.base import CONTROL_HZ, GO_TIME_LIMIT_S, TIME_LIMIT_S, Task
from sim.tasks.descriptions import DescribeLocation, SayWhatYouSee
from sim.tasks.games import Bring, PositionYourself, Push, PutOn, PutUnder, Row, Touch
from sim.tasks.probes import Colour, Count, Existence, Go, Lift, Position
from sim.tasks.sequence import TwoInARow

TIME_LIMITS_S = {"go": GO_TIME_LIMIT_S}
"""Time limit per instruction kind; every other kind gets `TIME_LIMIT_S` (2 min)."""


def describe(ref: Ref) -> str:
    """Returns a reference in words for error messages ("object 'rubber duck' coloured orange")."""
    parts = [ref.category, repr(ref.type) if ref.type else "(any type)"]
    if ref.colour:
        parts.append(f"coloured {ref.colour}")
    if ref.not_colour:
        parts.append(f"not {ref.not_colour}")
    if ref.anchor is not None:
        parts.append(f"{ref.anchor_relation} {describe(ref.anchor)}")
    return " ".join(parts)


def _inventory(scene: SceneState, category: str) -> str:
    if category == "landmark":
        names = [lm.key for lm in scene.landmarks]
    else:
        pool = scene.objects if category == "object" else scene.furniture
        names = [f"{e.colour} {e.type}" for e in pool]
    return ", ".join(names) or "none"


def _resolve(
    scene: SceneState, ref: Ref | None, kind: str, role: str, categories: tuple[str, ...]
) -> tuple[str, ...]:
    """Returns the keys a reference means; raises ValueError if it is missing, of the wrong kind or absent."""
    if ref is None:
        raise ValueError(f"{kind} instruction: {role} is missing")
    if ref.category not in categories:
        raise ValueError(
            f"{kind} instruction: {role} must be a {' or '.join(categories)}, not a {ref.category}"
        )
    keys = matches(ref, scene)
    if not keys:
        raise ValueError(
            f"{kind} instruction: no {describe(ref)} in this room (its {ref.category} items: "
            f"{_inventory(scene, ref.category)})"
        )
    return keys


def task_for(
    room: RoomSpec | SceneState,
    instruction: Instruction,
    *,
    delay_steps: int = 0,
    time_limit_s: float | None = None,
    control_hz: int = CONTROL_HZ,
) -> Task:
    """Returns the task judging `instruction` in a room (a spec, or the scene when it is given).

    References are resolved now, against the room as it is: the X of "lift the duck on the table" stays
    that duck after it leaves the table. A request the room cannot satisfy (nothing matches X or Y, or a
    kind of thing the instruction cannot take) raises ValueError naming what is missing.
    """
    scene = scene_of_room(room) if isinstance(room, RoomSpec) else room
    if not isinstance(scene, SceneState):
        raise ValueError(f"task_for room: need a RoomSpec or a SceneState, got {type(room).__name__}")
    if not isinstance(instruction, Instruction):
        raise ValueError(f"task_for instruction: need an Instruction, got {type(instruction).__name__}")
    kind = instruction.kind
    common = {
        "instruction": instruction,
        "time_limit_s": TIME_LIMITS_S.get(kind, TIME_LIMIT_S) if time_limit_s is None else time_limit_s,
        "delay_steps": delay_steps,
        "control_hz": control_hz,
    }
    obj, any_cat = ("object",), ("object", "furniture", "landmark")
    x = instruction.target
    if kind == "go":
        return Go(targets=_resolve(scene, x, kind, "target", any_cat), **common)
    if kind in ("lift", "bring"):
        cls = Lift if kind == "lift" else Bring
        return cls(targets=_resolve(scene, x, kind, "target", obj), **common)
    if kind == "position":
        movers = _resolve(scene, x, kind, "target", obj)
        refs = _resolve(scene, instruction.reference, kind, "reference", ("object", "furniture"))
        return Position(movers=movers, references=refs, **common)
    if kind in ("put_on", "put_under"):
        targets = _resolve(scene, x, kind, "target", obj)
        cats = ("object", "furniture") if kind == "put_on" else ("furniture",)
        supports = _resolve(scene, instruction.reference, kind, "reference", cats)
        cls = PutOn if kind == "put_on" else PutUnder
        return cls(targets=targets, supports=supports, **common)
    if kind == "touch":
        targets = _resolve(scene, x, kind, "target", obj)
        ref = instruction.reference
        if ref is not None and ref.category == "landmark" and ref.type != "shelf":
            raise ValueError(
                "touch instruction: doors and windows are part of the wall; touch a shelf instead"
            )
        refs = _resolve(scene, ref, kind, "reference", any_cat)
        return Touch(targets=targets, references=refs, **common)
    if kind == "push":
        targets = _resolve(scene, x, kind, "target", obj)
        ref = instruction.reference
        tools = () if ref is None else _resolve(scene, ref, kind, "reference", obj)
        if tools and set(tools) <= set(targets):
            raise ValueError(f"push instruction: the Y ({describe(ref)}) must be another object than the X")
        starts = tuple((entity(scene, k).centre_m[0], entity(scene, k).centre_m[1]) for k in targets)
        return Push(targets=targets, starts_m=starts, tools=tools, **common)
    if kind == "arrange":
        if instruction.arrangement not in ARRANGEMENT_MEMBERS:
            raise ValueError(
                f"arrange instruction: arrangement {instruction.arrangement!r}; allowed: {tuple(ARRANGEMENT_MEMBERS)}"
            )
        lo, hi = ARRANGEMENT_MEMBERS[instruction.arrangement]
        if not lo <= len(instruction.members) <= hi:
            raise ValueError(
                f"arrange instruction: {len(instruction.members)} members for a {instruction.arrangement}; "
                f"need {lo} to {hi}"
            )
        members = tuple(
            _resolve(scene, m, kind, f"member {i}", obj) for i, m in enumerate(instruction.members)
        )
        if len(set().union(*members)) < len(members):
            raise ValueError(
                f"arrange instruction: {len(members)} members but fewer distinct objects match them"
            )
        return Arrange(members=members, arrangement=instruction.arrangement, **common)
    if kind == "say_what_you_see":
        return SayWhatYouSee(**common)
    if kind == "describe_location":
        return DescribeLocation(targets=_resolve(scene, x, kind, "target", obj), **common)
    if kind == "two_in_a_row":
        first, second = (
            task_for(scene, step, delay_steps=delay_steps, control_hz=control_hz)
            for step in instruction.steps
        )
        return TwoInARow(first=first, second=second, **common)
    if kind == "freestyle":
        raise ValueError(
            "freestyle instruction: no program judges a freestyle activity; people rate it (sim.prompts.JUDGED_BY)"
        )
    if kind == "row":
        if len(instruction.members) < 3:
            raise ValueError(f"row instruction: {len(instruction.members)} members; need 3 or more")
        members = tuple(
            _resolve(scene, m, kind, f"member {i}", obj) for i, m in enumerate(instruction.members)
        )
        if len(set().union(*members)) < len(members):
            raise ValueError(f"row instruction: {len(members)} members but fewer distinct objects match them")
        return Row(members=members, **common)
    if kind == "position_yourself":
        if instruction.relation is None:
            raise ValueError("position_yourself instruction: relation is missing; allowed: RELATIONS")
        if instruction.reference is not None:
            if instruction.relation != "near":
                raise ValueError(
                    "position_yourself instruction: only 'near' takes a reference (else: the setter)"
                )
            return Go(targets=_resolve(scene, instruction.reference, kind, "reference", any_cat), **common)
        return PositionYourself(relation=instruction.relation, **common)
    if kind == "colour":
        keys = _resolve(scene, x, kind, "target", ("object", "furniture"))
        # Several matches of different colours: any of them is right (a well-posed probe has one).
        return Colour(answers=frozenset(entity(scene, k).colour for k in keys), **common)
    if kind in ("existence", "count"):
        if x is None:
            raise ValueError(f"{kind} instruction: target is missing")
        if x.category not in ("object", "furniture"):
            raise ValueError(f"{kind} instruction: target must be an object or furniture, not a {x.category}")
        n = len(matches(x, scene))
        return Existence(answer=n > 0, **common) if kind == "existence" else Count(answer=n, **common)
    raise ValueError(f"task_for: instruction kind {kind!r} has no judge")
