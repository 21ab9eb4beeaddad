"""Episodes for annotation: the five types of the paper's table "Episode types used for annotation".

| type                  | setter          | solver      | termination                      |
| human-demonstration   | live human      | live human  | key press or 2 min limit          |
| solver-offline        | replayed human  | agent       | 2 min limit                       |
| setter-offline        | agent           | no-op       | 2 min limit                       |
| joint-offline         | agent           | agent       | 2 min limit                       |
| solver-online         | live human      | agent       | key press or 2 min limit          |

(appendix "Generating Episodes for Annotation"). `playroom generate --type T` plays the three offline types
(scripted players stand in for the people of human demonstrations, as everywhere in this project); the
live server records the two live ones.

Where the type is written: `EpisodeStart.seeds[EPISODE_TYPE_KEY]`, the index of the type in
`EPISODE_TYPES` (append-only), beside the other integers that reproduce the episode. The recordings schema
has no free-form header field and its reader refuses unknown fields, so a new field would make every
existing recording unreadable by older builds; `seeds` is an int map that readers already carry through.
Headers without the key (live sessions, older recordings) get their type from who played:
`episode_type(start)` reads a human setter with a non-human solver as solver-online, and anything else
as a human demonstration. A replayed setter is named `replay:SESSION/EPISODE` in its `RoleInfo`.

Offline episodes run the full `max_seconds` (the paper: "episodes always had a fixed duration of two
minutes"); the task check's verdict is latched and recorded as `task_success` without ending the episode,
unless `stop_at_verdict` asks for the cheaper early end.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

EPISODE_TYPES = ("human-demonstration", "solver-offline", "setter-offline", "joint-offline", "solver-online")
"""The paper's annotation episode types; append only (headers store the index)."""
OFFLINE_TYPES = ("solver-offline", "setter-offline", "joint-offline")
"""Types `playroom generate --type` plays besides human demonstrations."""
EPISODE_TYPE_KEY = "episode_type"
"""Key of `EpisodeStart.seeds` holding the index into EPISODE_TYPES."""
REPLAY_PREFIX = "replay:"
"""Prefix of a replayed setter's `RoleInfo.name`, followed by SESSION/EPISODE."""


def check_type(name: str) -> str:
    """Returns `name` if it is an episode type; raises ValueError listing the allowed ones."""
    if name not in EPISODE_TYPES:
        raise ValueError(f"episode type {name!r}; allowed: {', '.join(EPISODE_TYPES)}")
    return name


def mark(seeds: dict[str, int], episode_type: str) -> dict[str, int]:
    """Returns header seeds with the episode type recorded (for the generator and the live server)."""
    return dict(seeds) | {EPISODE_TYPE_KEY: EPISODE_TYPES.index(check_type(episode_type))}


def episode_type(start) -> str:
    """Returns the annotation type of an episode from its `recordings.protocol.EpisodeStart`."""
    index = start.seeds.get(EPISODE_TYPE_KEY)
    if index is not None:
        if not 0 <= index < len(EPISODE_TYPES):
            raise ValueError(
                f"EpisodeStart.seeds[{EPISODE_TYPE_KEY!r}]: {index}; expected 0..{len(EPISODE_TYPES) - 1}"
            )
        return EPISODE_TYPES[index]
    setter, solver = start.roles["setter"], start.roles["solver"]
    if setter.name.startswith(REPLAY_PREFIX):
        return "solver-offline"
    if setter.kind == "human" and solver.kind != "human":
        return "solver-online"
    return "human-demonstration"


# ------------------------------------------------------------------------------------------ players
class ReplaySetter:
    """Replays the setter's recorded actions step by step (the "replayed human" of solver offline eval)."""

    def __init__(self, episode) -> None:
        table = episode.table(["setter.move", "setter.look", "setter.grab", "setter.say"])
        self.moves = table.column("setter.move").to_pylist()
        self.looks = table.column("setter.look").to_pylist()
        self.grabs = table.column("setter.grab").to_pylist()
        self.says = table.column("setter.say").to_pylist()
        self.name = f"{REPLAY_PREFIX}{episode.start.session_id}/{episode.start.episode_id}"
        self.kind = episode.start.roles["setter"].kind

    def act(self, observation, scene):
        """Returns the recorded action of this step (nothing once the recording ends)."""
        from sim.actions import AvatarAction

        t = scene.step
        if t >= len(self.moves):
            return None
        look = self.looks[t]
        return AvatarAction(move=self.moves[t], look=(look[0], look[1]), grab=self.grabs[t], say=self.says[t])


POLICIES = ("scripted", "random", "idle")
"""Named players `make_player` accepts besides a checkpoint directory."""


def make_player(spec: str, role: str, rng: np.random.Generator, prompt: str = "", modifier: str = ""):
    """Returns the player a `--policy` value names, for a role (setters get the prompt)."""
    from sim.players import IdlePlayer, RandomPlayer

    if spec == "scripted":
        from sim.scripted import ScriptedSetter, ScriptedSolver

        if role == "solver":
            return ScriptedSolver(rng)
        setter = ScriptedSetter(rng)
        setter.reset(prompt, modifier or None)
        return setter
    if spec == "random":
        return RandomPlayer(rng)
    if spec == "idle":
        return IdlePlayer()
    if spec == "default" or Path(spec).is_dir():
        from training.policies import load_policy

        policy = load_policy(spec, seed=int(rng.integers(2**31 - 1)), role=role)
        if role == "setter":
            policy.reset(prompt=" ".join(p for p in (prompt, modifier) if p))
        return policy
    raise ValueError(f"--policy {spec!r}; allowed: {', '.join(POLICIES)}, default, or a checkpoint directory")


class InstructionJudge:
    """Judges the solver against the setter's first utterance (parsed, and resolved in the room).

    Its policy: only the setter's first utterance counts (one with no instruction, or one the room cannot
    judge, is a failed request, never passed over for a later line), judged from the step it was said in.
    """

    def __init__(self) -> None:
        self.task, self.said, self.problem = None, None, ""

    def feasible(self, scene) -> bool | None:
        """Returns whether the setter's first utterance is a valid, feasible request (None before it)."""
        from sim.tasks import instruction_check
        from sim.tasks.base import CONTROL_HZ

        if self.said is None:
            said = [(s, t) for s, who, t in scene.transcript if who == "setter" and t]
            if not said:
                return None
            self.said = said[0]
            step, text = self.said
            # Said in the action of step s - 1, heard from step s (`sim.tasks.base`). The tasks' default
            # rate (30 Hz): every offline world is built with `SimConfig`'s default, the same.
            check = instruction_check(scene, text, action_step=step - 1, control_hz=CONTROL_HZ)
            self.task, self.problem = check.task, check.problem
        return self.task is not None

    def __call__(self, scene) -> tuple[bool, bool | None, str]:
        ok = self.feasible(scene)
        if ok is None:
            return False, None, "waiting for the instruction"
        if not ok:
            return True, False, self.problem
        verdict = self.task.check(scene)
        return verdict.done, verdict.success, verdict.reason


def setter_judge(judge: InstructionJudge):
    """Returns a judge of the setter: success once its first utterance is a feasible instruction."""

    def judge_setter(scene):
        ok = judge.feasible(scene)
        if ok is None:
            return False, None, "waiting for the instruction"
        return True, bool(ok), "a feasible instruction" if ok else judge.problem

    return judge_setter


def latched(judge, stop_at_verdict: bool):
    """Returns a judge that keeps the first verdict and, unless `stop_at_verdict`, never ends the episode."""
    first: list = []

    def judge_latched(scene):
        if first:
            return (stop_at_verdict, *first[0][1:])
        done, success, state = judge(scene)
        if done:
            first.append((done, success, state))
            return stop_at_verdict, success, state
        return False, success, state

    return judge_latched


@dataclass(frozen=True)
class AnnotationSetup:
    """Who plays and who judges an annotation episode."""

    setter: object
    solver: object
    judge: object
    roles: dict
    prompt: str
    modifier: str


def annotation_setup(
    episode_type: str,
    rng: np.random.Generator,
    prompt: str,
    modifier: str,
    policy: str = "scripted",
    setter_policy: str | None = None,
    replay=None,
    stop_at_verdict: bool = False,
) -> AnnotationSetup:
    """Returns the players, judge and header roles of an offline annotation episode (reusable by servers)."""
    from recordings.capture import role_info
    from sim.players import IdlePlayer

    check_type(episode_type)
    solver_rng, setter_rng = rng.spawn(2)
    if episode_type == "solver-offline":
        if replay is None:
            raise ValueError(
                "solver-offline: pass the recorded episode whose setter is replayed (--replay DIR)"
            )
        setter = ReplaySetter(replay)
        solver = make_player(policy, "solver", solver_rng)
        judge = latched(InstructionJudge(), stop_at_verdict)
        roles = {"setter": role_info(setter, kind=setter.kind), "solver": role_info(solver)}
    elif episode_type == "setter-offline":
        setter = make_player(setter_policy or policy, "setter", setter_rng, prompt, modifier)
        solver = IdlePlayer()
        judge = latched(setter_judge(InstructionJudge()), stop_at_verdict)
        roles = {"setter": role_info(setter), "solver": role_info(solver)}
    elif episode_type == "joint-offline":
        setter = make_player(setter_policy or policy, "setter", setter_rng, prompt, modifier)
        solver = make_player(policy, "solver", solver_rng)
        if hasattr(setter, "judge"):  # the scripted setter judges its own game
            judge = latched(setter.judge, stop_at_verdict)
        else:
            judge = latched(InstructionJudge(), stop_at_verdict)
        roles = {"setter": role_info(setter), "solver": role_info(solver)}
    else:
        raise ValueError(
            f"episode type {episode_type!r} is not played offline: human demonstrations come from "
            "`playroom generate` without --type (or live sessions), solver-online from `playroom serve --record`"
        )
    return AnnotationSetup(setter, solver, judge, roles, prompt, modifier)


def replay_sources(root: str | Path) -> list:
    """Returns the recorded episodes under `root` whose setter spoke, in (session, episode) order."""
    from recordings.reader import iter_sessions

    out = []
    for session in iter_sessions(root):
        for episode in session:
            if any(episode.table(["setter.say"]).column("setter.say").to_pylist()):
                out.append(episode)
    if not out:
        raise ValueError(f"--replay {root}: no recorded episode with a setter utterance to replay")
    return out


def play_annotation_episode(
    world,
    episode_type: str,
    episode_id: int,
    seed: int,
    prompts,
    max_seconds: float,
    session=None,
    policy: str = "scripted",
    setter_policy: str | None = None,
    replay_episodes: list | None = None,
    stop_at_verdict: bool = False,
) -> dict:
    """Plays one offline annotation episode (recording it into `session` if given); returns a summary.

    Like `training.generate.play_language_game`, episode i is a pure function of (seed, i) (and, for a
    solver offline episode, of the replayed recording `i mod len(replay_episodes)`).
    """
    from recordings.capture import start_message
    from sim.prompts import sample_prompt
    from sim.room_spec import RoomSpec
    from sim.sampling import sample_room
    from training.rollout import run_episode

    seq = np.random.SeedSequence([seed, episode_id])
    prompt_rng, room_rng, players_rng = (np.random.default_rng(s) for s in seq.spawn(3))
    seeds = {"run": seed}
    replay = None
    if episode_type == "solver-offline":
        if not replay_episodes:
            raise ValueError("solver-offline: no episodes to replay (--replay DIR)")
        replay = replay_episodes[episode_id % len(replay_episodes)]
        room = RoomSpec.from_json(replay.start.roomspec_json)
        prompt, modifier = replay.start.prompt, replay.start.modifier
        seeds |= {"room": replay.start.room_seed, "replay_episode": replay.start.episode_id}
        kind = prompt
    else:
        choice = sample_prompt(prompt_rng, judgeable_only=True, prompts=prompts)
        room_seed = int(room_rng.integers(2**31 - 1))
        room = sample_room(room_seed)
        prompt, modifier, kind = choice.text, choice.modifier or "", choice.prompt
        seeds["room"] = room_seed
    observations = world.reset(room)
    if replay is None and (setter_policy or policy) == "scripted":
        # The scripted setter takes the prompt's name ("lift") and the modifier apart.
        player_prompt, player_modifier = choice.prompt, modifier
    else:  # a policy reads the text shown to people, prompt and modifier together
        player_prompt, player_modifier = prompt, ""
    setup = annotation_setup(
        episode_type,
        players_rng,
        player_prompt,
        player_modifier,
        policy,
        setter_policy,
        replay,
        stop_at_verdict,
    )
    episode = None
    if session is not None:
        start = start_message(
            world,
            session.session_id,
            episode_id,
            setup.roles,
            prompt=prompt,
            modifier=modifier,
            seeds=mark(seeds, episode_type),
        )
        episode = session.start_episode(start)
    max_steps = int(max_seconds * world.config.control_hz)
    outcome = run_episode(
        world,
        {"setter": setup.setter, "solver": setup.solver},
        max_steps,
        setup.judge,
        episode,
        episode_id,
        observations,
    )
    if episode is not None:
        episode.end(outcome.end_message(episode_id, verdict=None))  # raters and the task check judge
    return {
        "episode_id": episode_id,
        "episode_type": episode_type,
        "prompt": kind,
        "steps": outcome.steps,
        "success": outcome.success,
    }
