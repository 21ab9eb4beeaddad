"""The probes' fixed wordings (`sim.phrasing.fixed_wording`): the paper's sentences, read back by the solver."""

from __future__ import annotations

import numpy as np
import pytest

from sim.instructions import Instruction, Ref
from sim.phrasing import fixed_wording, render
from sim.scripted import bindings
from sim.tasks import HELD_OUT_KINDS, PROBE_KINDS, make_probe

DUCK = Ref("object", "rubber duck")


@pytest.mark.parametrize(
    "instruction, text",
    [
        (Instruction("go", target=Ref("landmark", "shelf")), "go near the wall shelf"),
        (Instruction("go", target=Ref("furniture", "dining table")), "go near the table"),
        (Instruction("go", target=Ref("object", "rubber duck", "orange")), "go near the orange duck"),
        (Instruction("lift", target=DUCK), "lift a duck"),
        (Instruction("lift", target=Ref("object", "rubber duck", "orange")), "lift an orange duck"),
        (Instruction("lift", target=Ref("object", "headphones")), "lift headphones"),
        (
            Instruction("position", target=Ref("object", "mug"), reference=Ref("furniture", "arm chair")),
            "put a mug near an armchair",
        ),
        (
            Instruction("position", target=DUCK, reference=Ref("object", "table lamp")),
            "put a duck near a lamp",
        ),
        (Instruction("colour", target=DUCK), "what colour is the duck?"),
        (Instruction("colour", target=Ref("furniture", "book case")), "what colour is the bookcase?"),
        (Instruction("existence", target=Ref("furniture", "arm chair")), "is there an armchair in the room?"),
        (Instruction("existence", target=Ref("object", "train")), "is there a train in the room?"),
        (Instruction("count", target=Ref("object", "teddy")), "how many teddies are there in the room?"),
        (Instruction("count", target=Ref("furniture", "chair")), "how many chairs are there in the room?"),
    ],
)
def test_fixed_wordings_are_the_papers_sentences_with_the_right_article(instruction, text):
    assert fixed_wording(instruction) == text


@pytest.mark.parametrize(
    "instruction, match",
    [
        (Instruction("bring", target=DUCK), r"Instruction.kind: 'bring' has no fixed probe wording; allowed"),
        (Instruction("lift"), "Instruction.target: None"),
        (Instruction("position", target=DUCK), "Instruction.reference: None"),
        (Instruction("lift", target=Ref("object")), "Instruction.target: .*names a type"),
        (
            Instruction("lift", target=Ref("object", "mug", not_colour="red")),
            "Instruction.target: .*not_colour",
        ),
        (
            Instruction(
                "go", target=Ref("object", "mug", anchor_relation="on", anchor=Ref("furniture", "bed"))
            ),
            "Instruction.target: .*anchor",
        ),
        (
            Instruction("position", target=DUCK, reference=Ref("furniture")),
            "Instruction.reference: .*names a type",
        ),
    ],
)
def test_instructions_without_a_fixed_wording_are_refused_by_field(instruction, match):
    with pytest.raises(ValueError, match=match):
        fixed_wording(instruction)


def _probes():
    for kind in PROBE_KINDS:
        for seed in range(40):
            yield make_probe(kind, np.random.default_rng([seed, 11]))[1]
    for kind in HELD_OUT_KINDS:
        for seed in range(10):
            yield make_probe(kind, np.random.default_rng([seed, 12]), held_out=("orange", "rubber duck"))[1]


def test_the_scripted_solver_reads_every_fixed_probe_wording_as_its_task():
    seen_kinds, seen_words = set(), set()
    for task in _probes():
        text = fixed_wording(task.instruction)
        parsed = bindings.parse(text)
        assert parsed is not None, text
        want = task.instruction
        assert (parsed.kind, parsed.target, parsed.reference) == (want.kind, want.target, want.reference), (
            text
        )
        assert fixed_wording(task.instruction) == text  # no generator: the same words every time
        seen_kinds.add(want.kind)
        seen_words.add(text)
    assert seen_kinds == set(PROBE_KINDS) and len(seen_words) > 100


def test_a_fixed_wording_does_not_depend_on_the_generator_a_paraphrase_does():
    instruction = Instruction("position", target=DUCK, reference=Ref("furniture", "bed"))
    paraphrases = {render(instruction, np.random.default_rng(seed)) for seed in range(20)}
    assert len(paraphrases) > 3 and fixed_wording(instruction) == "put a duck near a bed"
