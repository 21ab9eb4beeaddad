"""The setter's cues: 18 prompts and 10 modifiers, drawn with the paper's episode counts as weights.

Paper, appendix "Detailed Instructions": each episode's cue is a prompt ("Ask the other player to lift
something") and, in a subset of episodes, a modifier ("Try to refer to objects by colour"); the table "Numbers
of human demonstration episodes recorded for each combination of prompt and modifier" gives how often each
combination was played, which we use as sampling weights. The 18 prompts are the 17 of its table "Prompts
used in language games" and "do two things in a row", which only the episode table lists (its full text is
ours: `prompts.tsv` says so in its `text_from` column); the main text speaks of 24 base prompts, which the
appendix does not list.

Every prompt but "freestyle activity" is judged by a program (`sim.tasks`); freestyle is rated by people
(`JUDGED_BY`, the `judged_by` column). By default `sample_prompt` draws among all 49 combinations, the
paper's distribution; `judgeable_only=True` renormalises the counts over the 17 prompts a program judges
(98% of the table's episodes), and `prompts` restricts the draw further.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources

import numpy as np


def _rows(name: str) -> list[list[str]]:
    text = resources.files("sim").joinpath(f"data/{name}").read_text(encoding="utf-8")
    return [line.split("\t") for line in text.split("\n")[1:] if line]


PROMPTS: dict[str, str] = {name: text for name, text, _, _ in _rows("prompts.tsv")}
"""Prompt name -> full text the setter reads (18): the paper's table order, then "do two things in a row"."""
TEXT_FROM: dict[str, str] = {name: source for name, _, source, _ in _rows("prompts.tsv")}
"""Prompt name -> "paper" or "ours": whose words the full text is (ours only for "do two things in a row")."""
JUDGED_BY: dict[str, str] = {name: judge for name, _, _, judge in _rows("prompts.tsv")}
"""Prompt name -> "program" (a `sim.tasks` check) or "people" (freestyle: raters judge it)."""
MODIFIERS: dict[str, str] = {name: text for name, text in _rows("modifiers.tsv")}
"""Modifier name -> full text (10)."""
EPISODES: tuple[tuple[str, str | None, int], ...] = tuple(
    (prompt, modifier or None, int(count))
    for prompt, modifier, count in _rows("prompt_modifier_episodes.tsv")
)
"""(prompt, modifier or None, human episodes recorded): the 49 combinations the paper played."""

PROMPT_KINDS: dict[str, str | None] = {
    "go": "go",
    "lift": "lift",
    "position object": "position",
    "position yourself": "position_yourself",
    "bring me": "bring",
    "touch": "touch",
    "push object": "push",
    "make a row": "row",
    "arrange": "arrange",
    "put on top": "put_on",
    "put underneath": "put_under",
    "freestyle activity": "freestyle",
    "say what you see": "say_what_you_see",
    "question about colour": "colour",
    "question about existence": "existence",
    "describe location": "describe_location",
    "count": "count",
    "do two things in a row": "two_in_a_row",
}
"""Prompt -> the `Instruction` kind the scripted players play it as (each prompt its own kind)."""

assert set(PROMPT_KINDS) == set(PROMPTS) == set(TEXT_FROM) == set(JUDGED_BY)
assert len(PROMPTS) == 18 and len(MODIFIERS) == 10 and len(set(PROMPT_KINDS.values())) == 18
assert set(TEXT_FROM.values()) <= {"paper", "ours"} and set(JUDGED_BY.values()) <= {"program", "people"}
assert all(p in PROMPTS and (m is None or m in MODIFIERS) for p, m, _ in EPISODES)


@dataclass(frozen=True)
class PromptChoice:
    """A setter's cue: a prompt, an optional modifier and the text shown."""

    prompt: str
    """One of PROMPTS."""
    modifier: str | None
    """One of MODIFIERS, or None when the cue has none."""
    text: str
    """What the setter reads: "Ask the other player to lift something. Try to refer to objects by colour."."""

    def __post_init__(self) -> None:
        if self.prompt not in PROMPTS:
            raise ValueError(f"PromptChoice.prompt: {self.prompt!r}; allowed: {list(PROMPTS)}")
        if self.modifier is not None and self.modifier not in MODIFIERS:
            raise ValueError(f"PromptChoice.modifier: {self.modifier!r}; allowed: None or {list(MODIFIERS)}")

    @property
    def kind(self) -> str:
        """Returns the Instruction kind of the prompt."""
        return PROMPT_KINDS[self.prompt]


def judgeable(prompt: str) -> bool:
    """Returns whether a program can judge episodes of a prompt (all but freestyle)."""
    if prompt not in PROMPTS:
        raise ValueError(f"prompt: {prompt!r}; allowed: {list(PROMPTS)}")
    return JUDGED_BY[prompt] == "program"


def cue(prompt: str, modifier: str | None = None) -> PromptChoice:
    """Returns the cue for a prompt and modifier, with the full text the setter reads."""
    if prompt not in PROMPTS:
        raise ValueError(f"prompt: {prompt!r}; allowed: {list(PROMPTS)}")
    if modifier is not None and modifier not in MODIFIERS:
        raise ValueError(f"modifier: {modifier!r}; allowed: None or {list(MODIFIERS)}")
    text = PROMPTS[prompt] + "."
    if modifier is not None:
        text += " " + MODIFIERS[modifier] + "."
    return PromptChoice(prompt, modifier, text)


def cue_from_text(text: str) -> PromptChoice | None:
    """Returns the cue whose prompt (and modifier) a text spells, as `cue(...).text` or a viewer's
    "PROMPT / MODIFIER" shows it, or by their names ("count", "lift refer to objects by colour"); case,
    punctuation and spacing aside. None for any other text."""

    def norm(t: str) -> str:
        return " ".join("".join(c if c.isalnum() else " " for c in t.lower()).split())

    said = norm(text)
    for prompt, prompt_text in PROMPTS.items():
        for head in (norm(prompt_text), norm(prompt)):
            if said != head and not said.startswith(head + " "):
                continue
            rest = said[len(head) :].strip()
            if not rest:
                return cue(prompt)
            for modifier, modifier_text in MODIFIERS.items():
                if rest in (norm(modifier_text), norm(modifier)):
                    return cue(prompt, modifier)
    return None


def combinations(judgeable_only: bool = False) -> tuple[tuple[str, str | None, int], ...]:
    """Returns the (prompt, modifier, episodes) combinations, optionally only the judgeable ones."""
    return tuple(c for c in EPISODES if not judgeable_only or judgeable(c[0]))


def sample_prompt(
    rng: np.random.Generator, judgeable_only: bool = False, prompts: tuple[str, ...] | None = None
) -> PromptChoice:
    """Returns a cue drawn with the paper's per-combination episode counts as weights, renormalised over what
    is allowed: by default all 18 prompts (the paper's distribution); `judgeable_only` leaves freestyle out,
    `prompts` keeps only those named (the draw among them does not depend on the other prompts)."""
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng: {type(rng).__name__}; expected a numpy.random.Generator")
    if prompts is not None:
        unknown = [p for p in prompts if p not in PROMPTS]
        if unknown:
            raise ValueError(f"prompts: {unknown} unknown; allowed: {list(PROMPTS)}")
    pool = [c for c in combinations(judgeable_only) if prompts is None or c[0] in prompts]
    if not pool:
        raise ValueError(f"prompts: {prompts!r} has no judgeable prompt; judgeable: {judgeable_prompts()}")
    weights = np.array([c[2] for c in pool], dtype=np.float64)
    prompt, modifier, _ = pool[int(rng.choice(len(pool), p=weights / weights.sum()))]
    return cue(prompt, modifier)


def judgeable_prompts() -> tuple[str, ...]:
    """Returns the prompts a program can judge, in table order."""
    return tuple(p for p in PROMPTS if judgeable(p))
