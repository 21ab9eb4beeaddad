"""Automated setter metrics (paper section "Automated Setter Metrics", appendix "Setter Language Metrics").

Four numbers over a set of episodes, each computed from what the setter said and what the room held:

- `object_mention_accuracy`: of the setter utterances that name an object or a piece of furniture
  ("the red duck", "a table"), the fraction whose every mention exists in the room, with its colour when a
  colour is said (the paper: "how often a colour adjective with an object name is found in the room").
  Colours are canonicalised through `sim.lexicon.COLOUR_WORDS` as the appendix says ("turquoise" -> blue).
- `mean_utterance_words`: words per utterance, after the paper's text preprocessing (`sim.language`).
- `mean_utterances_per_episode`: setter utterances per episode (the paper's human row is 1 by construction:
  its table kept only human episodes with one instruction).
- `unigram_entropy_bits`: the entropy of the pooled 1-gram distribution of the setter's words, in bits.

`setter_metrics(episodes)` takes `SetterEpisode`s; `from_recording` and `from_transcript` build them from a
recorded episode or from a rollout's transcript, so the trainer's periodic evaluation and
`playroom eval setter DIR` compute the same thing.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

METRICS = (
    "object_mention_accuracy",
    "mean_utterance_words",
    "mean_utterances_per_episode",
    "unigram_entropy_bits",
)
"""The keys `setter_metrics` returns besides the counts."""

PAPER_SETTER_METRICS: dict[str, dict[str, float]] = {
    # Paper, table "Automated Setter Metrics" (object mention accuracy, words, utterances, entropy).
    "Human": {"object_mention_accuracy": 0.870, "mean_utterance_words": 6.31,
              "mean_utterances_per_episode": 1.0, "unigram_entropy_bits": 6.1},
    "BGR·A": {"object_mention_accuracy": 0.686, "mean_utterance_words": 5.59,
              "mean_utterances_per_episode": 0.856, "unigram_entropy_bits": 5.8},
    "BG·A": {"object_mention_accuracy": 0.691, "mean_utterance_words": 5.78,
             "mean_utterances_per_episode": 0.893, "unigram_entropy_bits": 5.8},
    "B·A": {"object_mention_accuracy": 0.660, "mean_utterance_words": 5.75,
            "mean_utterances_per_episode": 0.926, "unigram_entropy_bits": 5.8},
    "B": {"object_mention_accuracy": 0.241, "mean_utterance_words": 5.67,
          "mean_utterances_per_episode": 0.845, "unigram_entropy_bits": 5.8},
}  # fmt: skip
"""The paper's rows; the paper does not state the entropy's base: bits match its magnitudes (about 6)."""


@dataclass(frozen=True)
class SetterEpisode:
    """What a setter said in one episode and what the room held."""

    utterances: tuple[str, ...]
    """The setter's utterances, in order."""
    things: frozenset[tuple[str, str]]
    """(colour, type) of every small object and piece of furniture in the room."""


def room_things(room) -> frozenset[tuple[str, str]]:
    """Returns (colour, type) of every object and furniture item of a `sim.RoomSpec`."""
    return frozenset((o.colour, o.type) for o in (*room.objects, *room.furniture))


def from_transcript(room, transcript: Iterable[tuple[int, str, str]]) -> SetterEpisode:
    """Returns the setter episode of a rollout: its room (a RoomSpec) and `(step, role, text)` transcript."""
    return SetterEpisode(tuple(t for _, role, t in transcript if role == "setter" and t), room_things(room))


def from_recording(episode) -> SetterEpisode:
    """Returns the setter episode of a `recordings.reader.EpisodeReader`."""
    from sim.room_spec import RoomSpec

    room = RoomSpec.from_json(episode.start.roomspec_json)
    says = episode.table(["setter.say"]).column("setter.say").to_pylist()
    return SetterEpisode(tuple(s for s in says if s), room_things(room))


def mentions(text: str) -> list[tuple[str | None, str]]:
    """Returns the (colour or None, type) of every object or furniture name in a text, in order.

    A colour word counts when it comes directly before the name or one shape word before it
    ("the red round ball"); "the duck that is not red" is a mention of a duck with no colour.
    """
    from sim import language, lexicon

    words = language.normalise(text)
    nouns = {k: v for k, v in lexicon.NOUNS.items() if v[0] in ("object", "furniture")}
    longest = max(len(k) for k in nouns)
    out: list[tuple[str | None, str]] = []
    i = 0
    while i < len(words):
        for n in range(min(longest, len(words) - i), 0, -1):
            hit = nouns.get(tuple(words[i : i + n]))
            if hit is not None:
                colour = None
                for back in (1, 2):
                    if i - back >= 0 and words[i - back] in lexicon.COLOUR_WORDS:
                        colour = lexicon.COLOUR_WORDS[words[i - back]]
                        break
                out.append((colour, hit[1]))
                i += n
                break
        else:
            i += 1
    return out


def mention_correct(text: str, things: frozenset[tuple[str, str]]) -> bool | None:
    """Returns whether every thing a text names is in the room (None if it names nothing)."""
    found = mentions(text)
    if not found:
        return None
    types = {t for _, t in things}
    return all((t in types) if c is None else ((c, t) in things) for c, t in found)


def setter_metrics(episodes: Sequence[SetterEpisode]) -> dict[str, float]:
    """Returns the four setter metrics (see the module docstring) and the counts behind them.

    A metric with nothing to average (no episodes, no utterances, no mentions) is NaN, not 0: an agent
    that never speaks has no object mention accuracy.
    """
    from sim import language

    episodes = list(episodes)
    utterances = [u for e in episodes for u in e.utterances]
    words = [language.normalise(u) for u in utterances]
    judged = [mention_correct(u, e.things) for e in episodes for u in e.utterances]
    judged = [j for j in judged if j is not None]
    counts = Counter(w for ws in words for w in ws)
    total = sum(counts.values())
    entropy = -sum(c / total * math.log2(c / total) for c in counts.values()) if total else math.nan
    nan = math.nan
    return {
        "object_mention_accuracy": sum(judged) / len(judged) if judged else nan,
        "mean_utterance_words": sum(map(len, words)) / len(words) if words else nan,
        "mean_utterances_per_episode": len(utterances) / len(episodes) if episodes else nan,
        "unigram_entropy_bits": entropy,
        "episodes": float(len(episodes)),
        "utterances": float(len(utterances)),
        "utterances_with_mentions": float(len(judged)),
    }


def setter_metrics_of_dir(root) -> dict[str, float]:
    """Returns the setter metrics of every recorded episode under a directory of sessions, and three
    rates beyond the paper's (NaN where nothing was counted):

    - `instruction_rate`: of the episodes where the setter spoke, how often its first utterance parses as
      an instruction a program can judge (`sim.phrasing.parse`);
    - `prompt_kind_rate`: of those, how often the instruction is of the kind the setter's prompt asked for;
    - `task_success_rate`: the fraction of episodes whose recorded task check succeeded, of the
      `episodes_judged` that have one (in setter-offline episodes: the first utterance is a feasible
      instruction, `training.annotation.setter_judge`).
    """
    from recordings.reader import iter_sessions
    from sim.phrasing import parse
    from sim.prompts import PROMPT_KINDS, cue_from_text

    recorded = [e for s in iter_sessions(root) for e in s]
    rows = [from_recording(e) for e in recorded]
    out = setter_metrics(rows)
    spoke = parsed = asked = 0
    for episode, row in zip(recorded, rows, strict=True):
        if not row.utterances:
            continue
        spoke += 1
        instruction = parse(row.utterances[0])
        if instruction is not None:
            parsed += 1
            prompt = cue_from_text(episode.start.prompt)
            asked += prompt is not None and instruction.kind == PROMPT_KINDS[prompt.prompt]
    out["instruction_rate"] = parsed / spoke if spoke else math.nan
    out["prompt_kind_rate"] = asked / parsed if parsed else math.nan
    judged = [e.end.task_success for e in recorded if e.end.task_success is not None]
    out["episodes_judged"] = float(len(judged))
    out["task_success_rate"] = sum(judged) / len(judged) if judged else math.nan
    return out
