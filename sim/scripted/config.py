"""Settings of the scripted players: how human-like (delayed, noisy, glancing) they are.

Noise follows DART (Laskey et al., 2017): with some probability per step the expert's action is replaced
by a perturbed one for a few steps, and the expert, being closed-loop, recovers from wherever that left
it, so demonstrations contain recoveries.
"""

from __future__ import annotations

from dataclasses import dataclass, replace


def _check_range(owner: str, name: str, value: tuple[int, int]) -> None:
    if len(value) != 2 or not all(isinstance(v, int) and v >= 0 for v in value) or value[0] > value[1]:
        raise ValueError(f"{owner}.{name}: {value!r}; need (lo, hi) non-negative integers with lo <= hi")


def _check_probability(owner: str, name: str, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{owner}.{name}: {value!r}; need a probability in [0, 1]")


ANSWER_FORMS = ("phrase", "word")
"""`SolverConfig.answer_form`'s values."""
FETCH_STYLES = ("walk-then-aim", "watch")
"""`SolverConfig.fetch`'s values."""


@dataclass(frozen=True)
class SolverConfig:
    """Imperfections of the scripted solver; `perfect()` turns them all off."""

    reaction_delay_steps: tuple[int, int] = (8, 30)
    """(lo, hi) steps, drawn uniformly, between hearing an instruction and starting on it."""
    noise_probability: float = 0.02
    """Chance per step of starting a perturbation that replaces the expert's actions."""
    noise_steps: tuple[int, int] = (2, 6)
    """(lo, hi) length of one perturbation, in steps."""
    noise_look: float = 0.6
    """Largest |look dx| and |look dy| of a perturbation."""
    glance_probability: float = 0.008
    """Chance per step of a glance: a short look aside while the expert keeps walking."""
    glance_steps: tuple[int, int] = (4, 10)
    """(lo, hi) length of one glance, in steps."""
    answer_delay_steps: tuple[int, int] = (10, 40)
    """(lo, hi) steps spent looking at what a colour question is about before answering."""
    survey_look: float = 0.5
    """|look dx| of the turn on the spot that existence and count questions answer after (0.5 turns a
    full circle in 4 s at the default 180 deg/s)."""
    survey_pitch_deg: float = -10.0
    """View pitch during that turn: a little down, so objects on the floor nearby stay in the frame."""
    recognise_steps: int = 3
    """Existence: steps an X must have been in view before the solver answers "yes" mid-turn."""
    answer_form: str = "phrase"
    """How colour, existence and count answers are worded: "phrase" draws one of a few forms ("red", "it is
    red", "its red"; "yes", "yes there is"; "three", "there are three"); "word" says only the answer word
    ("red", "yes", "three") and draws the same random number, so the two forms play the same episode up to
    the words. Ours (the paper's humans answered freely). A clone speaks one word a step and its utterance
    ends at its first no-op, so a phrase's lead words alone ("it", "there") are answers of the wrong kind."""
    max_attempts: int = 4
    """Tries at a placement before giving up (a dropped object that rolled away is fetched again)."""
    fetch: str = "walk-then-aim"
    """How the solver gets an object it is to pick up. "walk-then-aim" (every set recorded before this
    option): it walks to about 0.8 m looking ahead, so a floor object leaves the bottom of its 60-degree view
    about 1.9 m out and the last metre is walked blind, then looks down, aims and grabs; a clone has to
    remember where the object went. "watch" (ours): it keeps the object in view as it walks, the view
    pitched toward it, and grabs it as soon as it is the grasp target (outlined, within reach), so every
    step of the approach shows what the next action is about."""

    def __post_init__(self) -> None:
        for name in ("reaction_delay_steps", "noise_steps", "glance_steps", "answer_delay_steps"):
            _check_range("SolverConfig", name, getattr(self, name))
        for name in ("noise_probability", "glance_probability"):
            _check_probability("SolverConfig", name, getattr(self, name))
        if not 0.0 <= self.noise_look <= 1.0:
            raise ValueError(f"SolverConfig.noise_look: {self.noise_look!r}; need a value in [0, 1]")
        if self.max_attempts < 1:
            raise ValueError(f"SolverConfig.max_attempts: {self.max_attempts!r}; need at least 1")
        if not 0.0 < self.survey_look <= 1.0:
            raise ValueError(f"SolverConfig.survey_look: {self.survey_look!r}; need a value in (0, 1]")
        if not -75.0 <= self.survey_pitch_deg <= 75.0:
            raise ValueError(
                f"SolverConfig.survey_pitch_deg: {self.survey_pitch_deg!r}; need degrees in [-75, 75]"
            )
        if self.answer_form not in ANSWER_FORMS:
            raise ValueError(
                f"SolverConfig.answer_form: {self.answer_form!r}; allowed: {', '.join(ANSWER_FORMS)}"
            )
        if self.fetch not in FETCH_STYLES:
            raise ValueError(f"SolverConfig.fetch: {self.fetch!r}; allowed: {', '.join(FETCH_STYLES)}")
        if self.recognise_steps < 1:
            raise ValueError(f"SolverConfig.recognise_steps: {self.recognise_steps!r}; need at least 1")

    @classmethod
    def perfect(cls) -> SolverConfig:
        """Returns a solver with no delays, noise or glances."""
        return cls(
            reaction_delay_steps=(0, 0),
            noise_probability=0.0,
            glance_probability=0.0,
            answer_delay_steps=(0, 0),
        )


@dataclass(frozen=True)
class SetterConfig:
    """Habits of the scripted setter: how long it explores, how it speaks and watches."""

    explore_steps: tuple[int, int] = (60, 150)
    """(lo, hi) steps spent looking around (turning, a short walk) before speaking."""
    walk_probability: float = 0.5
    """Chance that exploration includes a short walk."""
    speak_delay_steps: tuple[int, int] = (5, 40)
    """(lo, hi) steps of "typing" between choosing an instruction and saying it."""
    glance_probability: float = 0.01
    """Chance per step of glancing away while watching the solver."""
    glance_steps: tuple[int, int] = (5, 15)
    """(lo, hi) length of one glance, in steps."""

    def __post_init__(self) -> None:
        for name in ("explore_steps", "speak_delay_steps", "glance_steps"):
            _check_range("SetterConfig", name, getattr(self, name))
        for name in ("walk_probability", "glance_probability"):
            _check_probability("SetterConfig", name, getattr(self, name))

    @classmethod
    def quick(cls) -> SetterConfig:
        """Returns a setter that looks around once and speaks at once (for probes and tests)."""
        return replace(cls(), explore_steps=(60, 60), walk_probability=0.0, speak_delay_steps=(0, 0))
