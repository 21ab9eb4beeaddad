"""The scripted players' links to words (`sim.phrasing`) and judges (`sim.tasks`), swappable in one place.

Those modules are written in parallel with this package. Until one is importable the fallbacks here are
deliberately plain and honest: no parser (the solver only follows `instruct(...)`), one bare template per
kind for speech, single-word answers, and no verdict (episodes run to their step limit).
"""

from __future__ import annotations

from sim.instructions import Instruction, Ref

try:  # pragma: no cover - depends on which parallel work has landed
    from sim import phrasing as _phrasing
except ImportError:  # pragma: no cover
    _phrasing = None
try:  # pragma: no cover
    from sim.tasks import task_for as _task_for
except ImportError:  # pragma: no cover
    _task_for = None

NUMBER_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")


def parse(text: str) -> Instruction | None:
    """Returns the instruction some words give, or None when they give none (or no parser is available)."""
    if _phrasing is None:
        return None
    return _phrasing.parse(text)


def render(instruction: Instruction, rng, modifier: str | None) -> str:
    """Returns the words a setter says for an instruction."""
    if _phrasing is not None:
        return _phrasing.render(instruction, rng, modifier)
    return _plain(instruction)


def answer_text(kind: str, value, rng) -> str:
    """Returns the words answering a question: a colour, yes/no or a number."""
    if _phrasing is not None and hasattr(_phrasing, "answer_text"):
        return _phrasing.answer_text(kind, value, rng)
    if kind == "existence":
        return "yes" if value else "no"
    if kind == "count":
        return NUMBER_WORDS[value] if 0 <= value < len(NUMBER_WORDS) else str(value)
    return str(value)


def task_for(scene, instruction: Instruction, delay_steps: int = 0):
    """Returns the judge of an instruction said at step `delay_steps`, or None when no judge is available."""
    if _task_for is None:
        return None
    return _task_for(scene, instruction, delay_steps=delay_steps)


def _name(ref: Ref | None) -> str:
    if ref is None:
        return "something"
    words = [w for w in (ref.colour, ref.type or {"object": "thing"}.get(ref.category, ref.category)) if w]
    text = "the " + " ".join(words)
    if ref.anchor is not None:
        text += f" {ref.anchor_relation} {_name(ref.anchor)}"
    return text


def _plain(ins: Instruction) -> str:
    x, y = _name(ins.target), _name(ins.reference)
    return {
        "go": f"go to {x}",
        "lift": f"lift {x}",
        "position": f"put {x} near {y}",
        "colour": f"what colour is {x}",
        "existence": f"is there {x} in the room",
        "count": f"how many {(ins.target.type if ins.target else None) or 'thing'}s are there",
        "bring": f"bring me {x}",
        "put_on": f"put {x} on {y}",
        "put_under": f"put {x} under {y}",
        "touch": f"touch {y} with {x}",
        "row": "put " + ", ".join(_name(m) for m in ins.members) + " in a row",
        "position_yourself": f"stand {(ins.relation or 'near').replace('_', ' ')} me",
    }[ins.kind]
