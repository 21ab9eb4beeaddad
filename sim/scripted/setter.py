"""`ScriptedSetter`: looks around the room, asks for something it has seen, watches, and judges.

Like a person given a prompt card ("Ask the other player to lift something"), it explores first (turns
on the spot, maybe walks a little), remembering only what came into view (`visible`,
`visible_furniture`, and wall landmarks inside its field of view); then it chooses an instruction
grounded in those things (`sim.scripted.choosing`), says it in words (`sim.phrasing.render`), turns to
watch the solver, and gives a verdict from the task judge of what it asked (`sim.tasks.instruction_check`;
none for freestyle, which people rate). It plays the prompt it was given: when nothing it has seen fits
that game it looks around again, then draws on the whole room, and refuses by name (`NoGameError`) only
when the room holds no such game at all (`choosing.feasible` says so before an episode starts).
"""

from __future__ import annotations

import math

import numpy as np

from sim.actions import NOOP, AvatarAction
from sim.config import SimConfig
from sim.instructions import INSTRUCTION_KINDS, Instruction
from sim.mjcf import CAMERA_FOVY_DEG
from sim.relations import entity, matches
from sim.scene import SceneState
from sim.scripted import bindings, choosing, skills
from sim.scripted.config import SetterConfig
from sim.scripted.motor import Motor
from sim.scripted.navigation import Goal
from sim.scripted.skills import Body

LANDMARK_SIGHT_M = 12.0
"""Farthest a landmark can be noticed."""
LOOK_AGAIN = 5
"""More looks around (a turn, maybe a walk) before the setter draws on the whole room for its game."""


class NoGameError(ValueError):
    """The room holds no game of the setter's prompt (e.g. "arrange" with one object): draw another room."""


class ScriptedSetter:
    """The scripted setter; call `reset`, then `act` once per step, and `verdict` to judge."""

    role = "setter"

    def __init__(
        self,
        rng: np.random.Generator,
        config: SetterConfig | None = None,
        sim_config: SimConfig | None = None,
    ) -> None:
        self.rng = rng
        self.config = config or SetterConfig()
        self.sim_config = sim_config or SimConfig()
        self._body = Body(self.role, Motor.of(self.sim_config), rng, self.sim_config.hold_distance_m)
        w, h = self.sim_config.view_size
        self._tan_half = (
            math.tan(math.radians(CAMERA_FOVY_DEG) / 2) * w / h,
            math.tan(math.radians(CAMERA_FOVY_DEG) / 2),
        )
        self.reset("go")

    def reset(self, prompt: str, modifier: str | None = None, instruction: Instruction | None = None) -> None:
        """Starts an episode for a prompt (or an instruction kind), with an optional modifier.

        Pass `instruction` to say that instead of choosing one (probe tasks fix the instruction).
        """
        kind = choosing.kind_of(prompt)
        if kind not in INSTRUCTION_KINDS:
            raise ValueError(
                f"ScriptedSetter.reset prompt: {prompt!r}; allowed: {sorted(choosing.PROMPT_KINDS)} or {INSTRUCTION_KINDS}"
            )
        self.prompt, self.modifier, self.kind = prompt, modifier, kind
        self.instruction: Instruction | None = instruction
        self.text = ""
        self.task = None
        self.seen: dict[str, set[int]] = {"object": set(), "furniture": set(), "landmark": set()}
        self._plan = None

    def act(self, observation, scene: SceneState) -> AvatarAction:
        """Returns this step's action."""
        self._body.update(observation, scene)
        self._remember(observation, scene)
        if self._plan is None:
            self._plan = self._play()
        try:
            return next(self._plan)
        except StopIteration:
            self._plan = iter(())
            return NOOP

    def verdict(self, scene: SceneState):
        """Returns the judge's verdict on the episode so far, or None before the instruction is said."""
        if self.task is None:
            return None
        return self.task.check(scene)

    def judge(self, scene: SceneState) -> tuple[bool, bool | None, str]:
        """Returns `verdict` as an offline episode's judge takes it: (done, success, state), with state
        "waiting" before the instruction is said."""
        verdict = self.verdict(scene)
        return (
            (False, None, "waiting") if verdict is None else (verdict.done, verdict.success, verdict.reason)
        )

    # ---------------------------------------------------------------------------------------- memory
    def _remember(self, observation, scene: SceneState) -> None:
        self.seen["object"].update(observation.visible)
        self.seen["furniture"].update(observation.visible_furniture)
        pose = observation.pose
        cam = np.array(pose.camera_pos_m)
        cy, sy, cp, sp = (
            math.cos(pose.yaw_rad),
            math.sin(pose.yaw_rad),
            math.cos(pose.pitch_rad),
            math.sin(pose.pitch_rad),
        )
        forward = np.array([cy * cp, sy * cp, sp])
        right = np.array([sy, -cy, 0.0])
        up = np.cross(right, forward)
        for i, lm in enumerate(scene.landmarks):
            rel = np.array(lm.pos_m) - cam
            depth = float(rel @ forward)
            if not 0.2 < depth < LANDMARK_SIGHT_M:
                continue
            if abs(rel @ right) < depth * self._tan_half[0] and abs(rel @ up) < depth * self._tan_half[1]:
                self.seen["landmark"].add(i)

    # ---------------------------------------------------------------------------------------- behaviour
    def _play(self):
        body, cfg, rng = self._body, self.config, self.rng
        lo, hi = cfg.explore_steps
        steps = int(rng.integers(lo, hi + 1))
        rate = float(rng.choice([-1.0, 1.0])) * min(1.0, 60.0 / max(1, steps))  # about one full turn
        half = steps // 2
        yield from skills.scan(body, half, rate)
        if rng.random() < cfg.walk_probability:
            yield from self._wander()
        yield from skills.scan(body, steps - half, rate)
        instruction = self.instruction or (yield from self._choose(rate))
        lo, hi = cfg.speak_delay_steps
        yield from skills.wait(body, int(rng.integers(lo, hi + 1)))
        self.instruction = instruction
        self.text = bindings.render(instruction, rng, self.modifier)
        # Said in this step's action: the transcript shows it one step later (`sim.tasks.base`). The setter
        # judges its own instruction, chosen to fit the room: one the room cannot judge is a bug, raised.
        if instruction.kind != "freestyle":  # people rate freestyle: no program judges it
            check = bindings.instruction_check(body.scene, instruction, action_step=body.scene.step)
            if check.task is None:
                raise ValueError(check.problem)
            self.task = check.task
        yield AvatarAction(say=self.text)
        steps = instruction.steps or (instruction,)
        # "Stand behind me" is asked in the setter's own frame: it holds its heading while the solver moves.
        still = any(s.kind == "position_yourself" and s.relation != "near" for s in steps)
        while True:
            yield from (skills.wait(body, 30) if still else self._watch())

    def _choose(self, rate: float):
        """Returns an instruction of the prompt's own game (a generator: it may look around again first)."""
        rng = self.rng
        rng.shuffle(list(choosing.LEGACY_FALLBACK_KINDS))  # see LEGACY_FALLBACK_KINDS: kept for replay
        for _ in range(LOOK_AGAIN):
            instruction = choosing.choose(self.kind, self._body.scene, self.seen, self.modifier, rng)
            if instruction is not None:
                return instruction
            yield from self._wander()
            yield from skills.scan(self._body, 60, rate)
        scene = self._body.scene
        instruction = choosing.choose(self.kind, scene, choosing.everything(scene), self.modifier, rng)
        if instruction is None:
            raise NoGameError(
                f"ScriptedSetter: this room holds no {self.prompt!r} game (modifier {self.modifier!r}); "
                "draw another room (sim.scripted.choosing.feasible checks one before an episode)"
            )
        # Drawn on the whole room: walk up to what it names but has not seen, and look at it, first.
        for key in self._unseen(instruction):
            e = entity(self._body.scene, key)
            x, y = (e.centre_m if hasattr(e, "centre_m") else e.pos_m)[:2]
            yield from skills.navigate(self._body, Goal.point(x, y, 2.0), max_steps=300)
            point = e.centre_m if hasattr(e, "centre_m") else (x, y, 0.5)
            yield from skills.look_at(self._body, point, 20)
        return instruction

    def _unseen(self, instruction: Instruction) -> list[str]:
        """Returns, per reference no seen thing matches, the key of one thing that it names."""
        scene, out = self._body.scene, []
        for step in instruction.steps or (instruction,):
            for ref in (step.target, step.reference, *step.members):
                if ref is None or ref.category == "landmark":
                    continue
                keys = matches(ref, scene)
                if keys and not any(int(k.split(":")[1]) in self.seen[ref.category] for k in keys):
                    out.append(keys[0])
        return out

    def _wander(self):
        body = self._body
        x, y = body.pos
        grid = body.grid()
        for _ in range(20):
            a, r = self.rng.uniform(-math.pi, math.pi), self.rng.uniform(1.0, 2.5)
            gx, gy = x + r * math.cos(a), y + r * math.sin(a)
            if grid.free(gx, gy):
                yield from skills.navigate(body, Goal.point(gx, gy, 0.3), max_steps=120)
                return True
        return False

    def _watch(self):
        body, cfg, rng = self._body, self.config, self.rng
        if cfg.glance_probability > 0 and rng.random() < cfg.glance_probability:
            lo, hi = cfg.glance_steps
            yield from skills.wait(
                body, int(rng.integers(lo, hi + 1)), look=(float(rng.choice([-0.4, 0.4])), 0.0)
            )
            return
        solver = body.scene.avatars["solver"]
        yield from skills.look_at(body, (*solver.pos_m, 1.0), 1)
