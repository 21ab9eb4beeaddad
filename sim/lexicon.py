"""The words for things: catalogue names and their synonyms, colours, shapes, relations and numbers.

`sim.phrasing` renders with the first names listed and parses every one of them. Parse keys are in
`language.normalise` form (plurals singular, "colour" -> "color"), so "the teddys" finds the teddy.
"""

from __future__ import annotations

from sim import language
from sim.catalogue import FURNITURE, OBJECT_COLOURS, SMALL_OBJECTS
from sim.instructions import Ref

LANDMARK_KINDS = ("door", "window", "shelf")

# (singular, plural) names per type; the first is the usual one. Every plural normalises to its singular.
OBJECT_NAMES: dict[str, tuple[tuple[str, str], ...]] = {
    "basketball": (("basketball", "basketballs"),),
    "book": (("book", "books"),),
    "cushion": (("cushion", "cushions"), ("pillow", "pillows")),
    "football": (("football", "footballs"), ("soccer ball", "soccer balls")),
    "hairdryer": (("hairdryer", "hairdryers"), ("hair drier", "hair driers")),
    "headphones": (("headphones", "headphones"),),
    "mug": (("mug", "mugs"), ("cup", "cups")),
    "picture frame": (("picture frame", "picture frames"), ("picture", "pictures"), ("frame", "frames")),
    "potted plant": (("potted plant", "potted plants"), ("plant", "plants")),
    "rubber duck": (("duck", "ducks"), ("rubber duck", "rubber ducks")),
    "table lamp": (("lamp", "lamps"), ("table lamp", "table lamps")),
    "teddy": (("teddy", "teddies"), ("teddy bear", "teddy bears")),
    "boat": (("boat", "boats"), ("ship", "ships")),
    "bus": (("bus", "buses"),),
    "car": (("car", "cars"),),
    "carriage": (("carriage", "carriages"),),
    "helicopter": (("helicopter", "helicopters"),),
    "keyboard": (("keyboard", "keyboards"),),
    "plane": (("plane", "planes"), ("airplane", "airplanes")),
    "robot": (("robot", "robots"),),
    "rocket": (("rocket", "rockets"),),
    "train": (("train", "trains"),),
    "racket": (("racket", "rackets"), ("tennis racket", "tennis rackets")),
}
FURNITURE_NAMES: dict[str, tuple[tuple[str, str], ...]] = {
    "arm chair": (("armchair", "armchairs"), ("arm chair", "arm chairs")),
    "book case": (("bookcase", "bookcases"), ("bookshelf", "bookshelves")),
    "chair": (("chair", "chairs"),),
    "chest": (("chest", "chests"),),
    "dining table": (("table", "tables"), ("dining table", "dining tables")),
    "stool": (("stool", "stools"),),
    "wardrobe": (("wardrobe", "wardrobes"), ("closet", "closets"), ("cupboard", "cupboards")),
    "bed": (("bed", "beds"),),
    "shelf": (("shelf", "shelves"),),
    "storage box": (("box", "boxes"), ("storage box", "storage boxes")),
}
LANDMARK_NAMES: dict[str, tuple[tuple[str, str], ...]] = {
    "door": (("door", "doors"),),
    "window": (("window", "windows"),),
    # Furniture has a shelf too; the wall-mounted landmark is the "wall shelf".
    "shelf": (("wall shelf", "wall shelves"),),
}
PARSE_ONLY_NAMES: dict[str, tuple[str, str]] = {
    "ball": ("object", "football"),  # ambiguous with basketball; a Ref names one type, so take the football
    "basket ball": ("object", "basketball"),
    "teddybear": ("object", "teddy"),
    "bear": ("object", "teddy"),
    "headphone": ("object", "headphones"),
    "hair dryer": ("object", "hairdryer"),
    "photo": ("object", "picture frame"),
    "photo frame": ("object", "picture frame"),
    "flower": ("object", "potted plant"),
    "locomotive": ("object", "train"),
    "book shelf": ("furniture", "book case"),
    "bookshelf": ("furniture", "book case"),
    "sofa": ("furniture", "arm chair"),
    "couch": ("furniture", "arm chair"),
    "desk": ("furniture", "dining table"),
    "cabinet": ("furniture", "wardrobe"),
    "container": ("furniture", "storage box"),
}

COLOUR_WORDS: dict[str, str] = {c: c for c in OBJECT_COLOURS} | {
    "aqua": "aquamarine",
    "turquoise": "aquamarine",
    "teal": "aquamarine",
    "cyan": "aquamarine",
    "violet": "purple",
}
"""Normalised word -> catalogue colour."""

SHAPE_WORDS: dict[str, tuple[str, ...]] = {
    "basketball": ("round", "circular"),
    "football": ("round", "circular"),
    "mug": ("round",),
    "table lamp": ("round",),
    "book": ("rectangular",),
    "keyboard": ("long", "rectangular"),
    "picture frame": ("rectangular", "square"),
    "train": ("long",),
    "bus": ("long", "rectangular"),
    "racket": ("long",),
    "rocket": ("pointy", "long"),
    "plane": ("pointy",),
    "cushion": ("square",),
    "bed": ("long", "rectangular"),
    "book case": ("rectangular",),
    "wardrobe": ("rectangular",),
    "chest": ("rectangular",),
    "storage box": ("rectangular", "square"),
    "dining table": ("rectangular",),
    "stool": ("round",),
}
"""Shape adjectives that fit a type (modifier "use shape words")."""

IGNORED_ADJECTIVES = frozenset(
    {"round", "circular", "rectangular", "long", "pointy", "pointed", "square", "squared", "rounded", "oval"}
    | {"big", "small", "large", "bigger", "smaller", "taller", "wooden", "other"}
)
"""Words before a noun that `parse` reads past (shape and size: a Ref does not record them)."""

DETERMINERS = frozenset({"the", "a", "an", "any", "some", "this", "that", "another"})
GENERIC_NOUNS = frozenset({"object", "thing", "toy", "item", "one"})

RELATION_PHRASES: dict[str, tuple[str, ...]] = {
    "on": ("on", "on top of"),
    "in": ("in", "inside"),
    "under": ("under", "underneath", "beneath"),
    "near": ("near", "next to", "close to", "beside"),
}
"""Anchor relation -> words ("the duck on top of the bed"); render draws from these, parse reads them all."""
PARSE_ONLY_RELATIONS = {"on": ("upon", "onto"), "in": ("inside of",), "under": ("below",)}
RELATION_PHRASES_PARSED = {
    r: p + PARSE_ONLY_RELATIONS.get(r, ()) + ("by",) * (r == "near") for r, p in RELATION_PHRASES.items()
}

POSITION_PHRASES: dict[str, tuple[str, ...]] = {
    "in_front_of": ("in front of me", "right in front of me"),
    "behind": ("behind me", "right behind me"),
    "left_of": ("to my left", "on my left", "to the left of me", "left of me"),
    "right_of": ("to my right", "on my right", "to the right of me", "right of me"),
    "near": ("near me", "next to me", "close to me", "beside me"),
}
"""position_yourself relation (relative to the setter) -> words."""

NEGATIONS = ("that is not {c}", "which is not {c}", "that isnt {c}", "that are not {c}", "which are not {c}")
NEGATIONS += (
    "that arent {c}",
    "but not the {c} one",
    "but not a {c} one",
    "except the {c} one",
    "not the {c} one",
)
"""Post-noun negations parse reads ("the duck that is not red"); render uses the first few and "non red"."""

NUMBER_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")
"""Canonical count answers are these words (digits 1-5 become them under the typo table anyway)."""


def _all_names():
    for category, table in (
        ("object", OBJECT_NAMES),
        ("furniture", FURNITURE_NAMES),
        ("landmark", LANDMARK_NAMES),
    ):
        for type_, names in table.items():
            for singular, plural in names:
                yield category, type_, singular, plural


def _nouns() -> dict[tuple[str, ...], tuple[str, str]]:
    nouns = {}
    for category, type_, singular, plural in _all_names():
        for name in (singular, plural):
            nouns.setdefault(tuple(language.normalise(name)), (category, type_))
    for name, value in PARSE_ONLY_NAMES.items():
        nouns.setdefault(tuple(language.normalise(name)), value)
    return nouns


NOUNS: dict[tuple[str, ...], tuple[str, str]] = _nouns()
"""Normalised name words -> (Ref category, type)."""

assert set(OBJECT_NAMES) == set(SMALL_OBJECTS) and set(FURNITURE_NAMES) == set(FURNITURE)


def name_options(ref: Ref, plural: bool = False) -> tuple[str, ...]:
    """Returns the names render may use for a Ref's type."""
    table = {"object": OBJECT_NAMES, "furniture": FURNITURE_NAMES, "landmark": LANDMARK_NAMES}[ref.category]
    if ref.type not in table:
        raise ValueError(f"Ref.type: {ref.type!r} is not a {ref.category} type; allowed: {sorted(table)}")
    return tuple(p if plural else s for s, p in table[ref.type])


def shape_words(type_: str) -> tuple[str, ...]:
    """Returns the shape adjectives that fit a type (empty if none does)."""
    return SHAPE_WORDS.get(type_, ())
