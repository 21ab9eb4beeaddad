"""`playroom generate`: scripted setter + scripted solver language games, written as recordings.

The paper trained on human-human language games; here scripted experts stand in for people. Episode `i`
of a run with seed `S` is a pure function of (S, i): its prompt, room, and both players' noise come from
`np.random.SeedSequence([S, i])`. Episodes are grouped into sessions of `SESSION_EPISODES`
(`DIR/session-0000/`, ...) so that workers never share a session writer; re-running skips every finished
episode, so an interrupted run resumes where it stopped. `DIR/generate.json` records the run's seed, prompts
and episode type, and a run with other ones is refused there rather than mixed in (`check_resume`).
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SESSION_EPISODES = 25
"""Episodes per session directory (fixed, so resuming with another worker count finds the same layout)."""
ROOM_DRAWS = 20
"""Rooms drawn for an episode before its prompt is refused as one no room holds."""
RUN_MANIFEST = "generate.json"
"""The file beside a run's sessions that records what decides its episodes (`run_options`)."""
RUN_FORMAT = "playroom-generate-run"
RUN_FORMAT_VERSION = 1


class RunMismatch(ValueError):
    """A run was asked to resume a directory written with another seed, prompt set or episode type."""


@dataclass(frozen=True)
class GenerateConfig:
    """What `playroom generate` plays and writes."""

    out: str
    """Directory that receives the sessions."""
    episodes: int
    """Number of episodes (ids 0 .. episodes-1)."""
    seed: int = 0
    """Run seed; episode i uses SeedSequence([seed, i])."""
    prompts: tuple[str, ...] | None = None
    """Restrict to these prompts (sampled with the paper's weights among them); None = all 18, the paper's
    distribution (freestyle episodes carry no verdict: people rate them)."""
    workers: int = 1
    """Processes; each takes whole sessions."""
    max_seconds: float = 120.0
    """Episode limit (paper: 2 minutes)."""
    codec: str = "h264"
    """Frame codec of the recordings (see `recordings.codec`)."""
    episode_type: str = "human-demonstration"
    """Annotation episode type (`training.annotation.EPISODE_TYPES`): scripted human stand-ins by default."""
    policy: str = "scripted"
    """The agent of the offline types: scripted, random, idle, default or a checkpoint directory."""
    setter_policy: str | None = None
    """The agent setter of setter/joint offline episodes (None: `policy`)."""
    replay: str | None = None
    """Recorded sessions whose setters solver-offline episodes replay."""
    stop_at_verdict: bool = False
    """End offline episodes at the task check's verdict instead of the paper's fixed 2 minutes."""
    linger_s: float = 1.0
    """Demonstrations play on this long after the setter's verdict (beyond the paper, whose human episodes
    ran on): without it a clone never sees a step after its answer and repeats the answer in live play."""
    answer_form: str = "word"
    """How the scripted solver words colour, existence and count answers (`SolverConfig.answer_form`):
    "word" (only the answer word) or "phrase" ("it is red", "there are three", or the word alone; the same
    episodes otherwise, and what every set before this option was). "word" by default since a clone of
    phrase answers often says only their lead words ("it", "there"): arm `w` against `d`, existence +0.30
    (docs/experiments/solver-competence.md, "Answer words")."""
    fetch: str = "walk-then-aim"
    """How the scripted solver gets an object it is to pick up (`SolverConfig.fetch`): "walk-then-aim" (every
    set before this option) or "watch" (the object kept in view on the way, grabbed on sight)."""

    def __post_init__(self) -> None:
        from training.annotation import EPISODE_TYPES, OFFLINE_TYPES

        if self.episode_type not in ("human-demonstration", *OFFLINE_TYPES):
            live = "solver-online is recorded by `playroom serve --record DIR` with a person as setter"
            raise ValueError(
                f"--type {self.episode_type!r}; allowed: human-demonstration, {', '.join(OFFLINE_TYPES)}"
                + (f" ({live})" if self.episode_type in EPISODE_TYPES else "")
            )
        if self.episode_type == "solver-offline" and not self.replay:
            raise ValueError(
                "--type solver-offline needs --replay DIR: recorded episodes whose setter is replayed"
            )
        if self.episodes < 1:
            raise ValueError(f"GenerateConfig.episodes: {self.episodes}; need at least 1")
        if self.workers < 1:
            raise ValueError(f"GenerateConfig.workers: {self.workers}; need at least 1")
        from sim.scripted.config import ANSWER_FORMS, FETCH_STYLES

        if self.answer_form not in ANSWER_FORMS:
            raise ValueError(f"--answers {self.answer_form!r}; allowed: {', '.join(ANSWER_FORMS)}")
        if self.fetch not in FETCH_STYLES:
            raise ValueError(f"--fetch {self.fetch!r}; allowed: {', '.join(FETCH_STYLES)}")
        if not 0.0 <= self.linger_s <= self.max_seconds:
            raise ValueError(f"GenerateConfig.linger_s: {self.linger_s}; need seconds in [0, max_seconds]")
        if self.prompts is not None:
            from sim.prompts import PROMPTS

            for p in self.prompts:
                if p not in PROMPTS:
                    raise ValueError(f"--prompts: {p!r} is not a prompt; allowed: {list(PROMPTS)}")


def run_options(config: GenerateConfig) -> dict:
    """Returns the options that decide which episodes a run plays (beside the episode index), by flag name:
    a resume must repeat them, or its episodes would not be the ones the directory holds."""
    options = {
        "seed": config.seed,
        "prompts": sorted(config.prompts) if config.prompts is not None else None,
        "type": config.episode_type,
    }
    if config.episode_type == "human-demonstration":  # the scripted solver speaks only in these
        options["answers"] = config.answer_form
        options["fetch"] = config.fetch
    return options


_BEFORE_MANIFEST_KEY = {"answers": "phrase", "fetch": "walk-then-aim"}
"""What a manifest written before an option was recorded means by its absence."""


def check_resume(config: GenerateConfig) -> None:
    """Records `run_options` in `config.out`, or raises RunMismatch naming the option (and the value the
    directory was written with) when it already holds a run with others.

    A directory written before `RUN_MANIFEST` existed is checked against its episodes' headers (the run
    seed and the episode type; its prompt set is not recorded there) and then gets the manifest.
    """
    out = Path(config.out)
    path = out / RUN_MANIFEST
    want = run_options(config)
    if path.exists():
        try:
            manifest = json.loads(path.read_text(encoding="utf-8"))
            recorded = {k: manifest[k] if k in manifest else _BEFORE_MANIFEST_KEY[k] for k in want}
            where = str(path)
            if manifest.get("format") != RUN_FORMAT:
                raise ValueError(f"format {manifest.get('format')!r}")
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise RunMismatch(
                f"{path}: not a readable run manifest ({exc}); write the run to another --out"
            ) from None
    else:
        recorded, where = _options_from_episodes(out), "its episodes' headers"
    for name, value in recorded.items():
        if value != want[name]:
            raise RunMismatch(
                f"--{name} {_flag(name, want[name])}: {out} holds a run generated with --{name} "
                f"{_flag(name, value)} ({where}); resume it with the same --{name}, or write to another --out"
            )
    if not path.exists():
        from recordings import schema

        out.mkdir(parents=True, exist_ok=True)
        manifest = {"format": RUN_FORMAT, "format_version": RUN_FORMAT_VERSION, **want}
        schema.write_atomic(path, schema.dump_json(manifest))


def _options_from_episodes(out: Path) -> dict:
    """Returns the seed and type a pre-manifest run recorded in its first finished episode, {} if none."""
    from recordings import schema
    from recordings.reader import EpisodeReader
    from training.annotation import episode_type

    if not out.is_dir():
        return {}
    for session in sorted(out.glob("session-*")):
        for directory in schema.episode_dirs(session):
            try:
                start = EpisodeReader(directory).start
            except schema.FormatError:
                continue  # `playroom recordings check` names it; another episode tells the run's options
            return {"seed": start.seeds.get("run"), "type": episode_type(start)}
    return {}


def _flag(name: str, value) -> str:
    """Returns an option's value as it is typed on the command line."""
    if name == "prompts":
        return shlex.join(value) if value is not None else "(none given)"
    return str(value)


def session_of(episode_id: int) -> str:
    """Returns the session id that holds an episode."""
    return f"session-{episode_id // SESSION_EPISODES:04d}"


def finished_episodes(session_dir: Path) -> set[int]:
    """Returns the ids of episodes already finished in a session directory."""
    from recordings import schema

    index = session_dir / schema.SESSION_INDEX
    if not index.exists():
        return set()
    return {int(e["episode_id"]) for e in schema.load_json(index, schema.SESSION_FORMAT)["episodes"]}


def play_language_game(
    world,
    episode_id: int,
    seed: int,
    prompts,
    max_seconds: float,
    session=None,
    linger_s: float = 0.0,
    answer_form: str = "phrase",
    fetch: str = "walk-then-aim",
) -> dict:
    """Plays one scripted language game (recording it into `session` if given), going on `linger_s` after
    the setter's verdict, the solver wording its answers in `answer_form` and fetching objects as `fetch`
    says; returns a summary."""
    from recordings.capture import role_info, start_message
    from sim.prompts import judgeable, sample_prompt
    from sim.room_scene import scene_of_room
    from sim.sampling import sample_room
    from sim.scripted import ScriptedSetter, ScriptedSolver, SolverConfig
    from sim.scripted.choosing import feasible
    from training.annotation import mark
    from training.rollout import run_episode

    seq = np.random.SeedSequence([seed, episode_id])
    prompt_rng, room_rng, setter_rng, solver_rng = (np.random.default_rng(s) for s in seq.spawn(4))
    choice = sample_prompt(prompt_rng, prompts=prompts)
    for _ in range(ROOM_DRAWS):  # a room that holds no such game (no three objects to arrange) is drawn again
        room_seed = int(room_rng.integers(2**31 - 1))
        room = sample_room(room_seed)
        if feasible(choice.prompt, scene_of_room(room), choice.modifier):
            break
    else:
        raise ValueError(
            f"episode {episode_id}: no room of {ROOM_DRAWS} draws holds a {choice.prompt!r} game"
        )
    observations = world.reset(room)
    setter = ScriptedSetter(setter_rng)
    solver = ScriptedSolver(solver_rng, SolverConfig(answer_form=answer_form, fetch=fetch))
    setter.reset(choice.prompt, choice.modifier or None)
    solver.reset()
    episode = None
    if session is not None:
        start = start_message(
            world,
            session.session_id,
            episode_id,
            {"setter": role_info(setter), "solver": role_info(solver)},
            prompt=choice.text,  # what the setter read, prompt and modifier together
            modifier=choice.modifier or "",
            seeds=mark({"run": seed, "room": room_seed}, "human-demonstration"),
        )
        episode = session.start_episode(start)

    max_steps = int(max_seconds * world.config.control_hz)
    linger = round(linger_s * world.config.control_hz)
    players = {"setter": setter, "solver": solver}
    # Freestyle has no program judge (people rate it): it plays the paper's full 2 minutes, verdict None.
    judged = setter.judge if judgeable(choice.prompt) else None
    outcome = run_episode(world, players, max_steps, judged, episode, episode_id, observations, linger)
    if episode is not None:
        episode.end(outcome.end_message(episode_id, verdict=outcome.success))  # the scripted setter judged
    return {
        "episode_id": episode_id,
        "prompt": choice.prompt,
        "steps": outcome.steps,
        "success": outcome.success,
    }


def _generate_session(args: tuple[GenerateConfig, str, list[int]]) -> list[dict]:
    config, session_id, episode_ids = args
    from recordings.codec import CodecConfig
    from recordings.writer import SessionWriter, WriterConfig
    from sim import Playroom, SimConfig

    os.environ.setdefault("LP_NUM_THREADS", "1")
    root = Path(config.out) / session_id
    done = finished_episodes(root)
    todo = [i for i in episode_ids if i not in done]
    if not todo:
        return []
    from recordings import schema

    for i in todo:  # an unfinished leftover of a crash: the episode is deterministic, so play it again
        leftover = root / (schema.episode_dir_name(i) + schema.PARTIAL_SUFFIX)
        if leftover.exists():
            shutil.rmtree(leftover)
    world = Playroom(SimConfig())
    replays = None
    if config.episode_type == "solver-offline":
        from training.annotation import replay_sources

        replays = replay_sources(config.replay)
    out = []
    # Chunks by steps alone (no wall-clock flush): the same seed writes the same frames whatever the load
    # (a chunk cut early by a busy machine would be compressed, and so decoded, differently).
    writer = WriterConfig(codec=CodecConfig(config.codec), max_chunk_s=float("inf"))
    with SessionWriter(root, session_id, writer) as session:
        for i in todo:
            if config.episode_type == "human-demonstration":
                out.append(
                    play_language_game(
                        world,
                        i,
                        config.seed,
                        config.prompts,
                        config.max_seconds,
                        session,
                        config.linger_s,
                        config.answer_form,
                        config.fetch,
                    )
                )
                continue
            from training.annotation import play_annotation_episode

            out.append(
                play_annotation_episode(
                    world,
                    config.episode_type,
                    i,
                    config.seed,
                    config.prompts,
                    config.max_seconds,
                    session,
                    config.policy,
                    config.setter_policy,
                    replays,
                    config.stop_at_verdict,
                )
            )
    world.close()
    return out


def generate(config: GenerateConfig, progress: bool = True) -> list[dict]:
    """Plays and records every unfinished episode of the run; returns summaries of those played now.

    Raises RunMismatch, before playing anything, when `config.out` holds a run with another seed, prompt
    set or episode type (`check_resume`).
    """
    from tqdm import tqdm

    shards: dict[str, list[int]] = {}
    for i in range(config.episodes):
        shards.setdefault(session_of(i), []).append(i)
    Path(config.out).mkdir(parents=True, exist_ok=True)
    check_resume(config)
    remaining = sum(
        len([i for i in ids if i not in finished_episodes(Path(config.out) / sid)])
        for sid, ids in shards.items()
    )
    jobs = [(config, sid, ids) for sid, ids in shards.items()]
    results: list[dict] = []
    with tqdm(total=remaining, desc="episodes", unit="ep", disable=not progress, dynamic_ncols=True) as bar:
        if config.workers == 1 or len(jobs) == 1:
            for job in jobs:
                for r in _generate_session(job):
                    results.append(r)
                    bar.update()
        else:
            import multiprocessing as mp

            with mp.get_context("spawn").Pool(min(config.workers, len(jobs))) as pool:
                for rs in pool.imap_unordered(_generate_session, jobs):
                    results.extend(rs)
                    bar.update(len(rs))
    return sorted(results, key=lambda r: r["episode_id"])


def bench(quick: bool = False, seed: int = 0, prompts: Sequence[str] | None = None) -> dict:
    """Returns `playroom bench generate` numbers: episodes per minute per core, steps per second."""
    import tempfile

    episodes = 4 if quick else 16
    with tempfile.TemporaryDirectory() as tmp:
        start, t0 = time.perf_counter(), os.times()
        results = generate(
            GenerateConfig(out=tmp, episodes=episodes, seed=seed, prompts=prompts), progress=False
        )
        wall, t1 = time.perf_counter() - start, os.times()
        # CPU of this process and of its (finished) encoder children: the honest "per core" denominator.
        cpu = (t1.user - t0.user) + (t1.system - t0.system)
        cpu_children = (t1.children_user - t0.children_user) + (t1.children_system - t0.children_system)
        size = sum(f.stat().st_size for f in Path(tmp).rglob("*") if f.is_file())
    steps = sum(r["steps"] for r in results)
    return {
        "episodes": len(results),
        "episodes_per_min_per_core": len(results) / ((cpu + cpu_children) / 60.0),
        "episodes_per_min_wall": len(results) / (wall / 60.0),
        "steps_per_s": steps / wall,
        "mean_steps_per_episode": steps / max(len(results), 1),
        "success_rate": float(np.mean([bool(r["success"]) for r in results])) if results else 0.0,
        "main_process_cpu_s": cpu,
        "encoder_cpu_s": cpu_children,
        "wall_s": wall,
        "bytes_per_step": size / max(steps, 1),
        "note": "one worker; per core = episodes per CPU-minute of the simulator and its encoder child together",
    }
