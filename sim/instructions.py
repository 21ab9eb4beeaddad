"""`Instruction`: what a setter asks for, in structured form.

One structure serves three parties: the task that judges an episode (its ground truth), the scripted
setter (which renders it into words through templates) and the scripted solver (which parses words back
into it). Text rendering and parsing live in `sim.phrasing`; judging lives in `sim.tasks`.
"""

from __future__ import annotations

from dataclasses import dataclass

INSTRUCTION_KINDS = (
    # The paper's six scripted probe tasks (appendix "Scripted Probe Tasks").
    "go",
    "lift",
    "position",
    "colour",
    "existence",
    "count",
    # Further language games a program can judge.
    "bring",
    "put_on",
    "put_under",
    "touch",
    "row",
    "position_yourself",
    # The paper's remaining language games (appendix "Language Games"); freestyle has no program judge.
    "push",
    "arrange",
    "say_what_you_see",
    "describe_location",
    "two_in_a_row",
    "freestyle",
)
"""Every kind of instruction the scripted players and tasks understand."""

QUESTION_KINDS = frozenset({"colour", "existence", "count", "say_what_you_see", "describe_location"})
"""Kinds answered in words: the episode ends on the solver's first utterance."""
ARRANGEMENTS = ("line", "cluster", "circle", "side_by_side")
"""Shapes "arrange" asks for (the prompt's "simple arrangement"; which shapes is ours)."""
ARRANGEMENT_MEMBERS = {"line": (3, 4), "cluster": (3, 4), "circle": (4, 5), "side_by_side": (2, 2)}
"""Arrangement -> (fewest, most) objects it takes: a circle of three is any triangle (ours)."""
STEP_KINDS = ("go", "lift", "position", "put_on", "bring", "position_yourself")
"""Kinds the scripted setter chains in "do two things in a row" (the judge takes any judged kind; touch is
left out because the scripted solver misses it 1 time in 5, ours)."""

REF_CATEGORIES = ("object", "furniture", "landmark")
RELATIONS = ("near", "in_front_of", "behind", "left_of", "right_of")
"""Spatial relations for "position yourself" (relative to the setter) and "go" (near only)."""


ANCHOR_RELATIONS = ("on", "in", "under", "near")
"""How a reference may be located by another ("the duck on the table", "the ball near the door")."""


@dataclass(frozen=True)
class Ref:
    """A reference to things in the room ("the red duck", "a chair", "the door", "the ball on the bed")."""

    category: str
    """One of REF_CATEGORIES."""
    type: str | None = None
    """Catalogue type ("rubber duck", "chair") or landmark kind ("door", "window", "shelf"); None = any."""
    colour: str | None = None
    """Catalogue colour, or None when not mentioned."""
    not_colour: str | None = None
    """A colour it is not ("the duck that is not red"), or None."""
    anchor_relation: str | None = None
    """One of ANCHOR_RELATIONS when the reference is located by `anchor`."""
    anchor: Ref | None = None
    """The thing it is on, in, under or near."""

    def __post_init__(self) -> None:
        if self.category not in REF_CATEGORIES:
            raise ValueError(f"Ref.category: {self.category!r}; allowed: {REF_CATEGORIES}")
        if (self.anchor is None) != (self.anchor_relation is None):
            raise ValueError("Ref: anchor and anchor_relation go together")
        if self.anchor_relation is not None and self.anchor_relation not in ANCHOR_RELATIONS:
            raise ValueError(f"Ref.anchor_relation: {self.anchor_relation!r}; allowed: {ANCHOR_RELATIONS}")


@dataclass(frozen=True)
class Instruction:
    """A structured instruction; fields a kind does not use stay None/empty."""

    kind: str
    """One of INSTRUCTION_KINDS."""
    target: Ref | None = None
    """X: what to go to, lift, move, ask about, bring, put, touch."""
    reference: Ref | None = None
    """Y: where X goes (position, put_on, put_under, touch)."""
    relation: str | None = None
    """For position_yourself: one of RELATIONS, relative to the setter."""
    members: tuple[Ref, ...] = ()
    """For row: the objects to line up (3 or more); for arrange: the group (see ARRANGEMENT_MEMBERS)."""
    arrangement: str | None = None
    """For arrange: one of ARRANGEMENTS."""
    steps: tuple[Instruction, ...] = ()
    """For two_in_a_row: the two instructions, in the order they are to be done."""
    text: str = ""
    """The words the setter said (empty for a structure not yet rendered)."""

    def __post_init__(self) -> None:
        if self.kind not in INSTRUCTION_KINDS:
            raise ValueError(f"Instruction.kind: {self.kind!r}; allowed: {INSTRUCTION_KINDS}")
        if self.relation is not None and self.relation not in RELATIONS:
            raise ValueError(f"Instruction.relation: {self.relation!r}; allowed: {RELATIONS}")
        if self.arrangement is not None and self.arrangement not in ARRANGEMENTS:
            raise ValueError(f"Instruction.arrangement: {self.arrangement!r}; allowed: {ARRANGEMENTS}")
        if self.kind == "two_in_a_row":
            if len(self.steps) != 2 or not all(isinstance(s, Instruction) for s in self.steps):
                raise ValueError(f"Instruction.steps: {self.steps!r}; two_in_a_row needs two Instructions")
            if any(s.kind in ("two_in_a_row", "freestyle") for s in self.steps):
                raise ValueError(
                    "Instruction.steps: each step is one judged game (not two_in_a_row or freestyle)"
                )
        elif self.steps:
            raise ValueError(f"Instruction.steps: only two_in_a_row takes steps, not {self.kind!r}")

    @property
    def is_question(self) -> bool:
        """Returns whether the solver must answer in words."""
        return self.kind in QUESTION_KINDS
