"""`LiveSession`: one Playroom stepping in real time, a policy in one role, humans in the others.

Every method that touches the simulator runs on the `Stepper` thread (`tick`, and the control jobs the
server hands it through `Stepper.call`); `say` and `teleop` only queue inputs under a lock, from any
thread, for the next tick. What is slow and needs no GL stays off that thread, so a new episode in one
session does not stall the others: rooms are sampled ahead (`NextRoom`, or `room_for` on the request's
thread) and the recording is written by the session's `Recorder` thread.
"""

from __future__ import annotations

import collections
import logging
import math
import threading
import time
from collections.abc import Callable

import cv2
import numpy as np

from agent_server.access import SessionAccess
from agent_server.config import ServerConfig
from agent_server.next_room import NextRoom, room_for
from agent_server.players import HUMAN, agent_prompt, draw_prompt, make_player, player_info
from agent_server.recorder import Recorder
from recordings import live, protocol
from recordings.capture import start_message, step_message
from recordings.writer import SessionWriter
from sim.actions import NOOP, AvatarAction
from sim.config import SimConfig
from sim.phrasing import fixed_wording
from sim.room_spec import ROLES, RoomSpec
from sim.tasks import instruction_check
from sim.world import Playroom

log = logging.getLogger("agent_server")
VIEWS = ("solver", "setter", "overhead")
MAX_QUEUED_LINES = 16
"""Lines a person may have waiting to be said at once (`LiveSession.say`); one is said each step."""
_REASONS = {True: "success", False: "failure", None: "abort"}


class LiveSession:
    """A live session: call `start()`, feed it inputs from any thread, `close()` saves the open episode."""

    def __init__(
        self,
        session_id: str,
        config: ServerConfig,
        publish: Callable[[str, bytes], None],
        index: int,
        writer: SessionWriter | None = None,
    ) -> None:
        self.session_id, self.config, self._put = session_id, config, publish
        self.sim_config = SimConfig(viewer_size=config.viewer_size, control_hz=config.control_hz)
        self.world = Playroom(self.sim_config)
        self._seeds = np.random.default_rng([config.seed, index])
        self._seeds_lock = threading.Lock()
        # The writer is made by the caller off the stepper thread (starting its encoder takes a while).
        self.recorder = Recorder(writer, name=f"recorder-{session_id}") if writer is not None else None
        self.finished = threading.Event()
        """Set once the recording is closed (`finish`)."""
        self._next_room = NextRoom()
        self._next_room.prepare(self._draw_seed())
        self.human_roles: set[str] = {"setter"}
        self.access = SessionAccess()
        """Its key, invite code and players (the server adds the opener); see `agent_server.access`."""
        self.clients: set[str] = set()
        self.orphaned_since: float | None = time.monotonic()
        self.paused = False
        self.failed = False
        """Set when a crashed step could not be recovered from: the session no longer steps (its clients
        see no new steps; closing it still saves what was recorded)."""
        self.episode_id = -1
        self.tick_times: collections.deque[float] = collections.deque(maxlen=100_000)
        self._lock = threading.Lock()
        self._said: dict[str, list[str]] = {r: [] for r in ROLES}
        self._teleop: dict[str, tuple[AvatarAction, int]] = {}
        self._idle = 0
        self._next_action = 0
        self._players: dict[str, object] = {}
        self._obs = None
        self._recording = False
        self._recorded = 0
        self._internals: dict[str, float | tuple[float, ...]] = {}
        self._reward = _reward_trace(config.reward_model)
        self._task = None
        self._task_text = ""
        self._task_state, self._task_reason, self._task_success = "", "", None
        self._prompt, self._modifier = "", ""
        self._room_seed = ""
        self._setter_said_step: int | None = None
        """The step of the agent setter's last spoken line this episode (None before its first)."""
        self._solver_spoke = False
        """Whether the solver has spoken since that line (which lets the setter's next line through)."""
        self._setter_held = 0
        self._started_at = time.monotonic()
        self._paused_at = self._started_at

    # ------------------------------------------------------------------------------- lifecycle
    def start(self, room: RoomSpec | None, prompt: str, human_role: str) -> dict[str, str]:
        """Starts the first episode in `room` (None: the next drawn one), on the stepper thread."""
        self.human_roles = {human_role}
        return self._start_episode(room, prompt, "")

    def close(self) -> None:
        """Ends the open episode (reason "abort") and frees the simulator (stepper thread); then call `finish`."""
        try:
            self._end_episode(None, None, reason="abort")
        finally:
            self.world.close()

    def finish(self) -> None:
        """Writes what the recorder holds and closes the recording (any thread but the stepper's)."""
        try:
            if self.recorder is not None:
                self.recorder.close()
        finally:
            self.finished.set()

    def room_for(self, seed: int | None, roomspec_json: str = "") -> RoomSpec:
        """Returns the room a request asks for, made on the caller's thread: its RoomSpec JSON, its seed's
        room, or the next drawn one (sampled ahead). Raises ValueError for a bad RoomSpec."""
        return room_for(seed, roomspec_json) or self._take_next_room()

    def _draw_seed(self) -> int:
        with self._seeds_lock:
            return int(self._seeds.integers(2**31))

    def _take_next_room(self) -> RoomSpec:
        if not self._next_room.ready:  # two requests raced for it: sample one here
            self._next_room.prepare(self._draw_seed())
        return self._next_room.take()

    # ------------------------------------------------------------------------------- inputs
    def say(self, role: str, text: str) -> int:
        """Queues an utterance; returns the step whose action carries it.

        Each line is its own utterance, said one per step in the order typed: two lines that reach the
        server within one step are heard on two steps, never run together into one line. At most
        `MAX_QUEUED_LINES` wait at a time (ValueError beyond), so a flood cannot build a backlog."""
        with self._lock:
            waiting = self._said[role]
            if len(waiting) >= MAX_QUEUED_LINES:
                raise ValueError(
                    f"Say.text: {len(waiting)} lines of {role!r} are still waiting to be said "
                    f"(at most {MAX_QUEUED_LINES}, one a step); say it again in a moment"
                )
            waiting.append(text)
            return self._next_action + len(waiting) - 1

    def judging(self, role: str, text: str) -> dict[str, str]:
        """Says what the task check will make of `text` said by `role` (on the stepper thread): {"judging":
        its instruction} once the setter's line builds a check, {"not_judged": why not} otherwise."""
        if role != "setter" or self._obs is None:
            return {}
        if self._task is not None:
            return {"judging": f"still the first instruction: {self._task_text}"}
        # Only whether a check builds matters here; once said, `_set_task` builds it from the line's own step.
        scene = self.world.scene(self._obs)
        with self._lock:
            waiting = list(self._said[role])
        for earlier in waiting:  # typed before this one and not yet said: the first that builds a check wins
            check = instruction_check(scene, earlier, action_step=0, control_hz=self.config.control_hz)
            if check.task is not None:
                return {"judging": f"still the first instruction: {_wording(check.instruction)}"}
        check = instruction_check(scene, text, action_step=0, control_hz=self.config.control_hz)
        if check.instruction is None:
            return {"not_judged": "no instruction the check can read: judged by you"}
        if check.task is None:
            return {"not_judged": f"{_without_kind(check.problem)}: judged by you"}
        return {"judging": _wording(check.instruction)}

    def teleop(self, role: str, action: AvatarAction, steps: int) -> int:
        """Holds `action` (its grab only on the first step) for `steps` steps; returns the first step."""
        with self._lock:
            self._teleop[role] = (action, steps)
            return self._next_action

    # ------------------------------------------------------------------------------- control jobs
    def new_episode(self, request: live.NewEpisode, room: RoomSpec | None = None) -> dict[str, str]:
        """Ends the current episode (abort) and starts another in `room` (from `room_for`; None: the next
        drawn one), on the stepper thread; a prompt an agent setter cannot play is refused first."""
        if request.prompt and "setter" not in (
            {request.human_role} if request.human_role else self.human_roles
        ):
            agent_prompt(request.prompt)  # raises ValueError naming the prompts it can play
        self._end_episode(None, None, reason="abort")
        if request.human_role:
            self.human_roles = {request.human_role}
        prompt, modifier = request.prompt, ""
        if request.draw_prompt:
            with self._seeds_lock:
                prompt, modifier = draw_prompt(self._seeds)
        return self._start_episode(room, prompt, modifier)

    def end_episode(self, request: live.EndEpisode) -> dict[str, str]:
        """Ends the episode with the human's verdict and starts the next room (on the session thread)."""
        success_step = request.success_step
        if request.verdict and success_step is None:
            success_step = self.world.step_count
        ended = self._end_episode(request.verdict, success_step)
        detail = self._start_episode(None, "", "")
        return {**ended, **{f"next_{k}": v for k, v in detail.items()}}

    def episode_detail(self) -> dict[str, str]:
        """Returns the open episode's room seed, prompt and modifier, for the OpenSession and JoinSession
        replies: a client subscribes to the session only after its first EpisodeStart was published."""
        return {"room_seed": self._room_seed, "prompt": self._prompt, "modifier": self._modifier}

    def draw_prompt(self) -> dict[str, str]:
        """Draws a prompt (and modifier) for the human setter; it is shown in the viewer and recorded."""
        with self._seeds_lock:
            prompt, modifier = draw_prompt(self._seeds)
        self._prompt, self._modifier = prompt, modifier
        return {"prompt": prompt, "modifier": modifier}

    def set_paused(self, paused: bool) -> dict[str, str]:
        """Pauses or resumes stepping; the episode's time limit does not count paused time."""
        if paused and not self.paused:
            self._paused_at = time.monotonic()
        elif not paused and self.paused:
            self._started_at += time.monotonic() - self._paused_at
        self.paused = paused
        return {"paused": str(paused).lower()}

    # ------------------------------------------------------------------------------- episodes
    def _policy(self, role: str) -> str:
        return self.config.setter_policy if role == "setter" else self.config.policy

    def _start_episode(self, room: RoomSpec | None, prompt: str, modifier: str) -> dict[str, str]:
        # Only building the sampled room happens here (MJCF, compile, GL upload: the GL context's thread).
        self._obs = self.world.reset(room if room is not None else self._take_next_room())
        if not self._next_room.ready:
            self._next_room.prepare(self._draw_seed())
        self.episode_id += 1
        policy_seed = self._draw_seed()
        rng = np.random.default_rng(policy_seed)
        cue = " ".join(f"{p.rstrip('.')}." for p in (prompt, modifier) if p)  # as `sim.prompts.cue` writes it
        self._players = {
            role: make_player(
                self._policy(role),
                role,
                rng,
                self.sim_config,
                cue if role == "setter" else "",
                self.config.setter_prompts,
                self.config.repeat_utterances,
            )
            for role in ROLES
            if role not in self.human_roles
        }
        roles = {
            role: HUMAN if role in self.human_roles else player_info(self._players[role], self._policy(role))
            for role in ROLES
        }
        if hasattr(self._players.get("setter"), "prompt_text"):  # the agent sets: record what it plays
            prompt, modifier = self._players["setter"].prompt_text, ""
        self._prompt, self._modifier = prompt, modifier
        self._task, self._task_state, self._task_reason, self._task_success = None, "", "", None
        self._setter_said_step, self._solver_spoke, self._setter_held = None, False, 0
        self._recorded, self._started_at, self._internals = 0, time.monotonic(), {}
        self._paused_at = self._started_at  # a paused new episode's clock starts when it resumes
        if self._reward is not None:
            self._reward.reset()
        with self._lock:
            # A person's line queued while the last episode ended goes to this one, not nowhere.
            self._said = {r: self._said[r] if r in self.human_roles else [] for r in ROLES}
            self._teleop = {}
            self._next_action = 0
        start = start_message(
            self.world, self.session_id, self.episode_id, roles, prompt, modifier, {"policy": policy_seed}
        )
        if self.recorder is not None:
            self.recorder.start_episode(start)
            self._recording = True
        self._publish(protocol.KEY_EPISODE_START, protocol.encode(start))
        self._room_seed = str(start.room_seed)
        log.info("session %s: episode %d in room seed %s", self.session_id, self.episode_id, start.room_seed)
        return {"episode_id": str(self.episode_id), "room_seed": str(start.room_seed), "prompt": prompt}

    def _end_episode(
        self, verdict: bool | None, success_step: int | None, reason: str | None = None
    ) -> dict[str, str]:
        if self._obs is None:
            return {}
        end = protocol.EpisodeEnd(
            episode_id=self.episode_id,
            num_steps=self._recorded,
            reason=reason or _REASONS[verdict],
            end_time_unix_s=time.time(),
            verdict=verdict,
            success_step=success_step,
            task_success=self._task_success,
        )
        path = ""
        if self._recording:
            path = str(self.recorder.end_episode(end))
            self._recording = False
        self._obs = None
        self._publish(protocol.KEY_EPISODE_END, protocol.encode(end))
        log.info(
            "session %s: episode %d ended (%s) after %d steps; %d agent-setter lines held back",
            self.session_id,
            end.episode_id,
            end.reason,
            self._recorded,
            self._setter_held,
        )
        return {"ended_episode": str(end.episode_id), "reason": end.reason, "saved": path}

    # ------------------------------------------------------------------------------- loop
    def tick(self) -> None:
        """Plays one step (or, paused, republishes the view a few times a second); never raises."""
        if self.failed:
            return
        try:
            if self._obs is not None and not self.paused:
                self.tick_times.append(time.perf_counter())
                self._step()
            elif self._idle % max(1, self.config.control_hz // 4) == 0:
                self._publish_view(None, paused=True)
            self._idle += 1
        except Exception:  # a bug in one step must not kill the session: log it, save, go on
            log.exception(
                "session %s: step failed; the episode is saved and a new one starts", self.session_id
            )
            try:
                self._end_episode(None, None, reason="crashed")
                self._start_episode(None, "", "")
            except Exception:  # and a failing recovery must not stop the stepper (every other session)
                log.exception("session %s: could not start a new episode; it stops stepping", self.session_id)
                self.failed = True

    def _human_action(self, role: str) -> AvatarAction:
        with self._lock:
            # Inputs queued from now on ride on the next step's action.
            self._next_action = self.world.step_count + 1
            said = self._said[role].pop(0) if self._said[role] else ""
            action, left = self._teleop.get(role, (NOOP, 0))
            if left > 0:
                self._teleop[role] = (AvatarAction(action.move, action.look), left - 1)
            else:
                action = NOOP
        return AvatarAction(action.move, action.look, action.grab, said) if said else action

    def _step(self) -> None:
        world, obs = self.world, self._obs
        scene = world.scene(obs)
        self._check_task(scene)
        actions = {}
        for role in ROLES:
            if role in self.human_roles:
                actions[role] = self._human_action(role)
            else:
                actions[role] = AvatarAction.parse(self._players[role].act(obs[role], scene))
        if "setter" not in self.human_roles:
            actions["setter"] = self._bounded_setter(actions["setter"], actions["solver"].say)
        self._internals = _internals_of(self._players.get("solver"))
        if self._reward is not None:
            solver = obs["solver"]
            try:
                self._internals["reward"] = self._reward.step(solver.rgb, solver.heard, actions["solver"].say)
            except Exception:  # a broken reward model must not stop the session: play on without it
                log.exception(
                    "session %s: reward model failed; no reward trace from here on", self.session_id
                )
                self._reward = None
        for role, action in actions.items():
            if action.say and role == "setter" and self._task is None:
                self._set_task(scene, action.say)
        if self._recording:
            self.recorder.add_step(
                step_message(self.episode_id, world, obs, actions, self._task_state or None)
            )
            self._recorded += 1
        self._obs = world.step(actions)
        for role, action in actions.items():
            if action.say:
                said = protocol.Utterance(self.episode_id, world.step_count, role, action.say, time.time())
                self._publish(protocol.KEY_UTTERANCE, protocol.encode(said))
        self._publish_view(actions)
        if time.monotonic() - self._started_at > self.config.episode_limit_s:
            self._end_episode(None, None, reason="timeout")
            self._start_episode(None, "", "")

    def _bounded_setter(self, action: AvatarAction, solver_said: str) -> AvatarAction:
        """Returns the agent setter's action, its line dropped if it comes within `setter_hold_s` of the
        last one it said and the solver has not spoken since (`ServerConfig.setter_hold_s`).

        A held-back line is never said: the solver does not hear it and the recording does not hold it (it
        records what was said). Dropped rather than queued: a setter that keeps talking would only build up a
        backlog of stale instructions."""
        self._solver_spoke = self._solver_spoke or bool(solver_said)
        if not action.say:
            return action
        step, last = self.world.step_count, self._setter_said_step
        hold_steps = round(self.config.setter_hold_s * self.config.control_hz)
        if last is None or self._solver_spoke or step - last >= hold_steps:
            self._setter_said_step, self._solver_spoke = step, False
            return action
        self._setter_held += 1
        log.debug("session %s: agent setter's line held back: %r", self.session_id, action.say)
        return AvatarAction(action.move, action.look, action.grab)

    def _set_task(self, scene, text: str) -> None:
        """Builds the check of a setter line said in this step's action, judged from this step on.

        The session's policy (`_step` calls this only while there is no check): the first setter line that
        builds one is judged; a line with no instruction leaves the state as it was, one the room cannot
        judge says why and lets a later line try."""
        check = instruction_check(scene, text, action_step=scene.step, control_hz=self.config.control_hz)
        if check.instruction is None:
            return
        if check.task is None:
            self._task_state, self._task_reason = "", f"not checkable here: {check.problem}"
            return
        self._task = check.task
        self._task_state, self._task_reason = "pending", "waiting for the instruction"
        self._task_text = _wording(check.instruction)

    def _check_task(self, scene) -> None:
        if self._task is None or self._task_success is not None:
            return
        verdict = self._task.check(scene)
        state = "pending" if not verdict.done else ("success" if verdict.success else "failure")
        self._task_reason = verdict.reason
        if state != self._task_state:
            self._task_state = state
            if verdict.done:
                self._task_success = bool(verdict.success)
            check = protocol.TaskCheck(self.episode_id, scene.step, state, self._task_success)
            self._publish(protocol.KEY_TASK_CHECK, protocol.encode(check))

    def _publish(self, key: str, payload: bytes) -> None:
        self._put(key.format(session=self.session_id), payload)

    def loop_hz(self, window_s: float = 1.0) -> float:
        """Returns the measured step rate over the last `window_s` seconds."""
        times = self.tick_times
        if len(times) < 2:
            return 0.0
        now, n = times[-1], 0
        for t in reversed(times):
            if now - t > window_s:
                break
            n += 1
        span = now - times[-n] if n > 1 else 0.0
        return (n - 1) / span if span > 0 else 0.0

    def _publish_view(self, actions: dict[str, AvatarAction] | None, paused: bool = False) -> None:
        world = self.world
        if world.model is None or self._obs is None and not paused:
            return
        frames = {}
        quality = [cv2.IMWRITE_JPEG_QUALITY, self.config.jpeg_quality]
        for view in VIEWS:
            ok, jpeg = cv2.imencode(".jpg", world.render_view(view)[:, :, ::-1], quality)
            if ok:
                frames[view] = jpeg.tobytes()
        obs = self._obs or {}
        prompt = " / ".join(p for p in (self._prompt, self._modifier) if p)
        message = live.LiveStep(
            session_id=self.session_id,
            episode_id=max(self.episode_id, 0),
            step=world.step_count,
            sim_time_s=world.time_s,
            sent_unix_s=time.time(),
            paused=paused,
            frames=frames,
            heard={r: o.heard for r, o in obs.items()},
            move={r: a.move for r, a in (actions or {}).items()},
            look={r: tuple(a.look) for r, a in (actions or {}).items()},
            grab={r: a.grab for r, a in (actions or {}).items()},
            held={r: o.held for r, o in obs.items()},
            task_state=self._task_state,
            task_reason=self._task_reason[:200],
            prompt=prompt,
            human_roles=tuple(sorted(self.human_roles)),
            loop_hz=round(self.loop_hz(), 3),
            internals=self._internals if not paused else {},
        )
        self._publish(live.KEY_VIEWER, live.encode(message))


def _wording(instruction) -> str:
    """Returns the instruction in the probes' fixed words, or as typed for kinds the probes never make."""
    try:
        return fixed_wording(instruction)
    except ValueError:
        return instruction.text


def _without_kind(reason: str) -> str:
    """Returns a task builder's reason without its "lift instruction: " prefix."""
    head, sep, rest = reason.partition(" instruction: ")
    return rest if sep and " " not in head else reason


def _reward_trace(directory: str):
    """Returns a fresh per-session reward trace of the hosted reward model, or None when none is hosted."""
    if not directory:
        return None
    from training.policies import load_reward_trace

    return load_reward_trace(directory)


def _internals_of(player: object) -> dict[str, float | tuple[float, ...]]:
    """Returns a policy's `last_internals` fit for the wire (finite numbers, at most 64 per vector); {} for
    players that have none (scripted, random)."""
    found = getattr(player, "last_internals", None) or {}
    out: dict[str, float | tuple[float, ...]] = {}
    for name, value in list(found.items())[:64]:
        if isinstance(value, tuple | list):
            values = tuple(float(v) for v in value[: live.MAX_INTERNAL_VALUES])
            if values and all(math.isfinite(v) for v in values):
                out[str(name)[:64]] = values
        elif isinstance(value, int | float) and math.isfinite(value):
            out[str(name)[:64]] = float(value)
    return out
