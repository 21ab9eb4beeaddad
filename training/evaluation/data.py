"""Evaluation-model examples: what the model sees of an episode, and where labelled episodes come from.

An example (appendix "Evaluation models", "Inputs"): `frames` selected evenly from the step of the setter's
instruction to the end of the episode (32 by default), the setter's first utterance as 16 ids and the
solver's first utterance as 10 ids, both through the agent's typo correction (`sim.language.encode`), the
binary label, and the index of the first selected frame on or after the moment of success (`num_frames`
for a failure) for the success-frame head.

Sources:
- `generate_examples`: plays probe tasks and scripted language games with the solvers of
  `training.evaluation.agents` (deliberate failures included) and labels each by its task check; shards of
  `SHARD_EPISODES` episodes (`DIR/shard-0000.npz`, ...) so a run resumes, and example `i` is a pure function
  of `(seed, i)`.
- `examples_from_recordings`: recorded episodes, labelled by the majority of their ratings when rated
  (ties unsuccessful, section "Observational human evaluation") and else by the recorded task check.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from training.evaluation.agents import SOLVER_AGENTS, is_agent

INSTRUCTION_TOKENS = 16
"""Setter instruction ids (appendix "Evaluation models": "pad with zeros to fill 16 tokens")."""
ANSWER_TOKENS = 10
"""Solver emission ids (appendix "Evaluation models": "pad with zeros to fill 10 tokens")."""
SHARD_EPISODES = 25
"""Episodes per shard file of `generate_examples`."""
PROBE_SOURCES = ("colour", "existence", "count", "go", "lift", "position")
"""Probe tasks (`sim.tasks.make_probe`) usable as example sources."""
GAME_PROMPTS = ("lift", "go", "position object", "put on top", "bring me", "question about colour")
"""Scripted language-game prompts of the `game` source by default (`GenerateExamplesConfig.games`): the six
the README's evaluation model was trained on (`make eval-model`)."""
ALL_GAMES = "all"
"""`GenerateExamplesConfig.games` value for every prompt a program judges (`sim.prompts.judgeable_prompts`:
17 of the 18; freestyle has no label without raters), drawn with the paper's per-combination weights."""


@dataclass
class Examples:
    """A batch of examples as arrays (N examples)."""

    frames: np.ndarray
    """uint8 (N, F, H, W, 3): the solver's first-person frames."""
    instruction: np.ndarray
    """int32 (N, 16): the setter's first utterance."""
    answer: np.ndarray
    """int32 (N, 10): the solver's first utterance (zeros if it said nothing)."""
    label: np.ndarray
    """bool (N,): success."""
    success_frame: np.ndarray
    """int32 (N,): first frame index on or after the moment of success; F for a failure."""
    agent: np.ndarray
    """str (N,): which solver played (a SOLVER_AGENTS name, or the recorded solver's name)."""
    source: np.ndarray
    """str (N,): "probe:lift", "game:go", "recording:SESSION/EPISODE", ..."""

    def __len__(self) -> int:
        return len(self.label)

    def subset(self, index) -> Examples:
        """Returns the examples at `index` (an int array or a boolean mask)."""
        return Examples(**{k: v[index] for k, v in vars(self).items()})

    @staticmethod
    def concatenate(parts: Sequence[Examples]) -> Examples:
        """Returns the examples of every part, in order."""
        if not parts:
            raise ValueError("Examples.concatenate: no parts (no examples found)")
        return Examples(**{k: np.concatenate([vars(p)[k] for p in parts]) for k in vars(parts[0])})

    def save(self, path: str | Path) -> None:
        """Writes the examples as one compressed .npz (atomically)."""
        path = Path(path)
        tmp = path.with_name("." + path.name)  # hidden: `load_examples` never reads a half-written file
        np.savez_compressed(
            tmp, **{k: (v.astype(str) if v.dtype == object else v) for k, v in vars(self).items()}
        )
        os.replace(tmp, path)

    @staticmethod
    def load(path: str | Path) -> Examples:
        """Reads examples written by `save`; raises ValueError naming a missing array."""
        with np.load(path, allow_pickle=False) as data:
            missing = [k for k in Examples.__dataclass_fields__ if k not in data]
            if missing:
                raise ValueError(f"{path}: not an evaluation-model example file (missing {missing})")
            return Examples(**{k: data[k] for k in Examples.__dataclass_fields__})


def select_frames(first_step: int, last_step: int, num_frames: int) -> np.ndarray:
    """Returns `num_frames` step indices evenly spaced from `first_step` to `last_step` inclusive."""
    if last_step < first_step:
        raise ValueError(f"select_frames: last_step {last_step} is before first_step {first_step}")
    return np.round(np.linspace(first_step, last_step, num_frames)).astype(np.int64)


def success_frame_index(steps: np.ndarray, success_step: int | None) -> int:
    """Returns the first index of `steps` on or after `success_step`; len(steps) if none (a failure)."""
    if success_step is None:
        return len(steps)
    after = np.nonzero(steps >= success_step)[0]
    return int(after[0]) if len(after) else len(steps) - 1


def make_example(
    frames_by_step,
    transcript: Iterable[tuple[int, str, str]],
    last_step: int,
    success: bool,
    success_step: int | None,
    num_frames: int,
) -> dict | None:
    """Returns one example's arrays from an episode's frames (indexable by step) and transcript.

    None when the setter never spoke: without an instruction there is nothing to evaluate.
    """
    from sim import language

    transcript = list(transcript)
    said = [(s, t) for s, who, t in transcript if who == "setter" and t]
    if not said:
        return None
    first_step, instruction = said[0]
    first_step = min(first_step, last_step)
    answers = [t for s, who, t in transcript if who == "solver" and t and s >= first_step]
    steps = select_frames(first_step, last_step, num_frames)
    return {
        "frames": np.stack([frames_by_step[int(s)] for s in steps]),
        "instruction": language.encode(instruction, INSTRUCTION_TOKENS),
        "answer": language.encode(answers[0] if answers else "", ANSWER_TOKENS),
        "label": bool(success),
        "success_frame": success_frame_index(steps, success_step if success else None),
    }


def stack(rows: list[dict], agents: list[str], sources: list[str]) -> Examples:
    """Returns examples from `make_example` rows and their agent and source names."""
    return Examples(
        frames=np.stack([r["frames"] for r in rows]),
        instruction=np.stack([r["instruction"] for r in rows]).astype(np.int32),
        answer=np.stack([r["answer"] for r in rows]).astype(np.int32),
        label=np.array([r["label"] for r in rows], bool),
        success_frame=np.array([r["success_frame"] for r in rows], np.int32),
        agent=np.array(agents, dtype=str),
        source=np.array(sources, dtype=str),
    )


# ------------------------------------------------------------------------------------------ generation
@dataclass(frozen=True)
class GenerateExamplesConfig:
    """What `generate_examples` plays."""

    out: str
    """Directory for the shards (re-running skips finished shards)."""
    episodes: int
    """Number of episodes (ids 0 .. episodes-1)."""
    seed: int = 0
    """Run seed; episode i uses SeedSequence([seed, i])."""
    agents: tuple[str, ...] = SOLVER_AGENTS
    """Solvers, taken in turn (episode i plays agents[i % len(agents)])."""
    game_fraction: float = 0.25
    """Share of episodes that are scripted language games; the rest are probe tasks."""
    games: tuple[str, ...] | str = GAME_PROMPTS
    """The prompts of the language-game episodes (judgeable ones), or `ALL_GAMES`."""
    num_frames: int = 32
    """Frames per example (appendix "Evaluation models": default 32)."""
    max_seconds_after_instruction: float = 60.0
    """The episode is cut this long after the instruction (unsuccessful unless won by then): the paper's
    60 s truncation of solver episodes for its raters (appendix "Truncation of Frame Sequences"); it also
    halves the cost of a failure that would run to the 2-minute limit."""
    workers: int = 1
    """Processes; each plays whole shards."""

    def __post_init__(self) -> None:
        if self.episodes < 1:
            raise ValueError(f"GenerateExamplesConfig.episodes: {self.episodes}; need at least 1")
        for a in self.agents:
            if not is_agent(a):
                raise ValueError(
                    f"GenerateExamplesConfig.agents: {a!r}; allowed: {', '.join(SOLVER_AGENTS)}, default or "
                    "a checkpoint directory"
                )
        if self.games != ALL_GAMES:
            from sim.prompts import PROMPTS, judgeable

            bad = [g for g in self.games if g not in PROMPTS or not judgeable(g)]
            if bad or not self.games:
                raise ValueError(
                    f"GenerateExamplesConfig.games: {bad or '()'} not judgeable prompts; allowed: "
                    f"{ALL_GAMES!r} or names of {[p for p in PROMPTS if judgeable(p)]}"
                )
        if not 0.0 <= self.game_fraction <= 1.0:
            raise ValueError(f"GenerateExamplesConfig.game_fraction: {self.game_fraction}; need [0, 1]")
        if self.num_frames < 2:
            raise ValueError(f"GenerateExamplesConfig.num_frames: {self.num_frames}; need at least 2")


class _FrameCollector:
    """Stands in for an episode writer: keeps the solver's frame of every step, by step."""

    def __init__(self) -> None:
        self.frames: dict[int, np.ndarray] = {}

    def add_step(self, step) -> None:
        self.frames[step.step] = np.array(step.frames["solver"], copy=True)


_WORLD = None


def _world():
    global _WORLD
    if _WORLD is None:
        from sim import Playroom, SimConfig

        _WORLD = Playroom(SimConfig(rendered_roles=("solver",)))
    return _WORLD


def play_example(config: GenerateExamplesConfig, episode_id: int) -> tuple[dict | None, str, str]:
    """Plays one labelled episode; returns (example arrays or None, agent name, source name)."""
    from sim.phrasing import render
    from sim.players import SayAt
    from sim.prompts import sample_prompt
    from sim.sampling import sample_room
    from sim.scripted import ScriptedSetter
    from sim.tasks import make_probe
    from training.evaluation.agents import make_agent
    from training.rollout import run_episode

    seq = np.random.SeedSequence([config.seed, episode_id])
    source_rng, setter_rng, solver_rng = (np.random.default_rng(s) for s in seq.spawn(3))
    agent = config.agents[episode_id % len(config.agents)]
    world = _world()
    if source_rng.random() < config.game_fraction:
        games = None if config.games == ALL_GAMES else tuple(config.games)
        choice = sample_prompt(source_rng, judgeable_only=True, prompts=games)
        observations = world.reset(sample_room(int(source_rng.integers(2**31 - 1))))
        setter = ScriptedSetter(setter_rng)
        setter.reset(choice.prompt, choice.modifier or None)
        source = f"game:{choice.prompt}"

        inner = setter.judge
    else:
        kind = PROBE_SOURCES[int(source_rng.integers(len(PROBE_SOURCES)))]
        spec, task = make_probe(kind, source_rng)
        observations = world.reset(spec)
        setter = SayAt(render(task.instruction, source_rng), task.delay_steps)
        source = f"probe:{kind}"

        def inner(scene):
            verdict = task.check(scene)
            return verdict.done, verdict.success, verdict.reason

    cap = round(config.max_seconds_after_instruction * world.config.control_hz)

    def judge(scene):
        done, success, state = inner(scene)
        said = [s for s, who, _ in scene.transcript if who == "setter"]
        if not done and said and scene.step >= said[0] + cap:
            return True, False, "cut 60 s after the instruction"
        return done, success, state

    solver = make_agent(agent, solver_rng)
    collector = _FrameCollector()
    outcome = run_episode(
        world,
        {"setter": setter, "solver": solver},
        int(180 * world.config.control_hz),
        judge,
        collector,
        episode_id,
        observations,
    )
    last = max(collector.frames)
    example = make_example(
        collector.frames,
        outcome.transcript,
        last,
        bool(outcome.success),
        outcome.success_step,
        config.num_frames,
    )
    return example, agent, source


def shard_path(out: str | Path, index: int) -> Path:
    """Returns the file of shard `index`."""
    return Path(out) / f"shard-{index:04d}.npz"


def _play_shard(args: tuple[GenerateExamplesConfig, int]) -> int:
    config, index = args
    os.environ.setdefault("LP_NUM_THREADS", "1")
    path = shard_path(config.out, index)
    if path.exists():
        return 0
    rows, agents, sources = [], [], []
    first = index * SHARD_EPISODES
    for i in range(first, min(first + SHARD_EPISODES, config.episodes)):
        example, agent, source = play_example(config, i)
        if example is not None:
            rows.append(example)
            agents.append(agent)
            sources.append(f"{source}#{i}")
    if rows:
        stack(rows, agents, sources).save(path)
    return len(rows)


def generate_examples(config: GenerateExamplesConfig, progress: bool = True) -> int:
    """Plays every unfinished shard of the run; returns the number of examples written now."""
    from tqdm import tqdm

    Path(config.out).mkdir(parents=True, exist_ok=True)
    shards = [
        i for i in range(-(-config.episodes // SHARD_EPISODES)) if not shard_path(config.out, i).exists()
    ]
    jobs = [(config, i) for i in shards]
    written = 0
    with tqdm(total=len(jobs), desc="shards", unit="shard", disable=not progress) as bar:
        if config.workers == 1 or len(jobs) <= 1:
            for job in jobs:
                written += _play_shard(job)
                bar.update()
        else:
            import multiprocessing as mp

            with mp.get_context("spawn").Pool(min(config.workers, len(jobs))) as pool:
                for n in pool.imap_unordered(_play_shard, jobs):
                    written += n
                    bar.update()
    return written


def load_examples(paths: Iterable[str | Path]) -> Examples:
    """Returns the examples of shard files, directories of shards, or recorded sessions, in order."""
    parts = []
    for p in map(Path, paths):
        if p.is_file():
            parts.append(Examples.load(p))
        elif p.is_dir() and sorted(p.glob("shard-*.npz")):
            parts.extend(Examples.load(f) for f in sorted(p.glob("shard-*.npz")))
        elif p.is_dir():
            found = examples_from_recordings(p)
            if found is not None:
                parts.append(found)
        else:
            raise ValueError(f"examples: {p} is neither an example file, a shard directory nor sessions")
    return Examples.concatenate(parts)


# ------------------------------------------------------------------------------------------ recordings
def recorded_label(episode) -> tuple[bool | None, int | None]:
    """Returns (label, success step) of a recorded episode for the solver.

    The majority of its solver ratings when rated (each rater's latest; ties unsuccessful, as in the paper's
    section "Observational human evaluation"; `recordings.agreement.majority`) with the median marked step,
    else the setter's verdict (a person's, live), else the recorded task check; (None, None) when nothing
    judged it.
    """
    label, step, _ = recorded_judgement(episode)
    return label, step


JUDGES = ("ratings", "verdict", "task check", "evaluation model")
"""What can judge a recorded episode, in the order it is asked (`recorded_judgement`, then the model)."""


def recorded_judgement(episode) -> tuple[bool | None, int | None, str | None]:
    """Returns (label, success step, judge) as `recorded_label`, with which of `JUDGES` gave the label (None
    when nothing judged it)."""
    from recordings.agreement import labels_by_item, majority

    ratings = [
        r for r in (getattr(episode, "ratings", None) or []) if getattr(r, "role", "solver") == "solver"
    ]
    by_rater = labels_by_item(ratings)
    if by_rater:
        label = majority(next(iter(by_rater.values())).values())
        steps = sorted(r.success_step for r in ratings if r.success and r.success_step is not None)
        return label, (steps[len(steps) // 2] if steps and label else None), "ratings"
    end = episode.end
    if end.verdict is not None:
        return bool(end.verdict), end.success_step if end.verdict else None, "verdict"
    if end.task_success is not None:
        return bool(end.task_success), end.success_step if end.task_success else None, "task check"
    return None, None, None


def recording_example(episode, label: bool, success_step: int | None, num_frames: int = 32) -> dict | None:
    """Returns a recorded episode's example arrays (`make_example`) with the given label, or None when it
    has no solver frames or the setter never spoke."""
    if "solver" not in episode.start.cameras or len(episode) == 0:
        return None
    table = episode.table(["step", "setter.say", "solver.say"]).to_pydict()
    transcript = []
    for step, setter, solver in zip(table["step"], table["setter.say"], table["solver.say"], strict=True):
        # A step's recorded `say` is heard from the next step on (`sim.tasks.base`).
        if setter:
            transcript.append((step + 1, "setter", setter))
        if solver:
            transcript.append((step + 1, "solver", solver))
    frames = episode.frames("solver")
    return make_example(frames, transcript, len(frames) - 1, label, success_step, num_frames)


def examples_from_recordings(root: str | Path, num_frames: int = 32) -> Examples | None:
    """Returns the labelled examples of every recorded episode under `root` (None if there are none).

    Episodes without a label (unrated and unjudged) or without a setter utterance are left out.
    """
    from recordings.reader import iter_sessions

    rows, agents, sources = [], [], []
    for session in iter_sessions(root):
        for episode in session:
            label, success_step = recorded_label(episode)
            example = None if label is None else recording_example(episode, label, success_step, num_frames)
            if example is None:
                continue
            rows.append(example)
            agents.append(episode.start.roles["solver"].name or episode.start.roles["solver"].kind)
            sources.append(f"recording:{episode.start.session_id}/{episode.start.episode_id}")
    return stack(rows, agents, sources) if rows else None
