"""What the scripted solver says for "say what you see" and "describe location", from what is true now.

The words come from `sim.description_words`, the reader the judges use, and name things by their usual
names (`sim.lexicon.name_options`), so every true answer reads back as true.
"""

from __future__ import annotations

import math

import numpy as np

from sim.description_words import location_text, seen_text
from sim.instructions import Ref
from sim.lexicon import RELATION_PHRASES, name_options
from sim.scene import Landmark, SceneObject, SceneState
from sim.tasks.descriptions import true_relation


def _name(e) -> tuple[str, str | None]:
    if isinstance(e, Landmark):
        return name_options(Ref("landmark", e.kind))[0], None
    category = "object" if isinstance(e, SceneObject) else "furniture"
    return name_options(Ref(category, e.type))[0], e.colour


def seen_answer(
    scene: SceneState, visible: tuple[int, ...], visible_furniture: tuple[int, ...], rng
) -> str | None:
    """Returns words naming 1 to 3 things in view (nearest objects first, maybe a furniture item), or None."""
    me = scene.avatars["solver"].camera_pos_m
    objects = sorted((scene.objects[i] for i in visible), key=lambda o: math.dist(me, o.centre_m))
    things = [_name(o) for o in objects[: int(rng.integers(1, 3))]]
    if visible_furniture and (not things or rng.random() < 0.5):
        things.append(_name(scene.furniture[visible_furniture[int(rng.integers(len(visible_furniture)))]]))
    if not things:
        return None
    things = list(dict.fromkeys(things))  # "a duck and a duck" says one thing twice
    things = [(n, c if rng.random() < 0.7 else None) for n, c in things]
    return seen_text(things, rng)


def location_answer(scene: SceneState, key: str, rng: np.random.Generator) -> str | None:
    """Returns a true statement of where object `key` is ("it is on the table"), or None if none is at hand."""
    found = true_relation(scene, key)
    if found is None:
        return None
    relation, e = found
    name, colour = _name(e)
    return location_text(
        str(rng.choice(RELATION_PHRASES[relation])), name, colour if rng.random() < 0.5 else None, rng
    )
