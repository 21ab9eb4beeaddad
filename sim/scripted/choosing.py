"""What a scripted setter asks for: an `Instruction` grounded in things it has actually seen.

Prompts map to instruction kinds (`PROMPT_KINDS`); the paper's prompts that no program can judge map to
the nearest judged kind ("push object" -> touch, "arrange" -> row, "say what you see" -> colour,
"describe location" -> go; "freestyle activity" and "do two things in a row" draw any kind). References
name the type, and the colour when the modifier asks for colours or the type alone would be ambiguous.
"""

from __future__ import annotations

import numpy as np

from sim.catalogue import FURNITURE, OBJECT_COLOURS, SMALL_OBJECTS
from sim.instructions import RELATIONS, Instruction, Ref
from sim.relations import NEAR_M, distance_to, entity, matches, rests_on
from sim.scene import SceneState

PROMPT_KINDS = {
    "go": "go",
    "lift": "lift",
    "position object": "position",
    "position yourself": "position_yourself",
    "bring me": "bring",
    "touch": "touch",
    "push object": "touch",
    "make a row": "row",
    "arrange": "row",
    "put on top": "put_on",
    "put underneath": "put_under",
    "freestyle activity": None,
    "say what you see": "colour",
    "question about colour": "colour",
    "question about existence": "existence",
    "describe location": "go",
    "count": "count",
    "do two things in a row": None,
}
"""Instruction kind per prompt (None: any kind)."""
ANY_KINDS = ("go", "lift", "position", "bring", "put_on", "touch", "colour", "existence", "count")
UNDER_FURNITURE = {"dining table": 0.5}
"""Furniture with open space below its top, and the tallest object that fits under it (metres). Chairs and
beds are left out: the solver gets objects under them about half the time (the legs and the low frame
catch them)."""
FORBIDDEN_BY_MODIFIER = {"not bed, door, or window": frozenset({"bed", "door", "window"})}


def kind_of(prompt_or_kind: str) -> str | None:
    """Returns the instruction kind a prompt asks for (a kind passes through; None: any kind)."""
    if prompt_or_kind in PROMPT_KINDS:
        return PROMPT_KINDS[prompt_or_kind]
    return prompt_or_kind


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
    raise ValueError(f"choose kind: {kind!r}; allowed: {sorted(set(PROMPT_KINDS.values()) - {None})}")
