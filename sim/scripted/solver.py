"""`ScriptedSolver`: an expert solver with privileged knowledge of the room that acts only through actions.

It reads the true scene (`SceneState`) to find what the setter means and plan, but moves, looks, grabs
and speaks with `AvatarAction`s exactly as a person at the keyboard would, so its episodes are
demonstrations. It waits for the setter's words, parses them (`sim.phrasing.parse`; `instruct` takes a
structured instruction directly), picks the nearest match of each reference and carries the task out.
Imperfections (`SolverConfig`): a reaction delay, DART-style perturbations it recovers from, glances.
"""

from __future__ import annotations

import math

import numpy as np

from sim.actions import NOOP, AvatarAction
from sim.answer_words import answer_word
from sim.config import SimConfig
from sim.instructions import Instruction, Ref
from sim.relations import distance_to, entity, is_under, matches, rests_on, rests_on_object
from sim.scene import SceneFurniture, SceneState
from sim.scripted import bindings, placing, skills, spots, talk
from sim.scripted.config import SolverConfig
from sim.scripted.motor import Motor, wrap
from sim.scripted.navigation import Goal
from sim.scripted.skills import Body

ARRIVE_M = 0.55
"""How close "go" gets to a target's footprint (the task asks for 1 m)."""
NEAR_OK_M = 0.9
"""A placed object counts as near its reference within this (the task asks for 1 m)."""
AIMED_RAD = 0.15
"""A colour question is answered with the thing this close to the middle of the view (radians)."""
COLOUR_LOOK_M = 1.2
"""How close a colour question's asker walks to a thing it cannot see from where it stands."""
PUSH_GOAL_M = 0.4
"""How far from where it stood the solver pushes an object, touching it with what it holds at the end (the
task asks for 0.3 m)."""
PUSH_GRAB_M = 1.35
"""How far from the tool the solver stands to grab it for a push."""
SPOT_OK_M = 0.08
"""An arranged object this far from its spot is set down again (up to two more passes)."""


class ScriptedSolver:
    """The scripted solver; call `act` once per step with that step's observation and scene."""

    role = "solver"

    def __init__(
        self,
        rng: np.random.Generator,
        config: SolverConfig | None = None,
        sim_config: SimConfig | None = None,
    ) -> None:
        self.rng = rng
        self.config = config or SolverConfig()
        sim_config = sim_config or SimConfig()
        self.motor = Motor.of(sim_config)
        self._body = Body(self.role, self.motor, rng, sim_config.hold_distance_m)
        self._body.watch_fetch = self.config.fetch == "watch"
        self.reset()

    def reset(self) -> None:
        """Forgets the instruction and any plan (call at the start of every episode)."""
        self.instruction: Instruction | None = None
        self._plan = None
        self._delay = 0
        self._heard_upto = -1
        self._burst: tuple[int, AvatarAction] = (0, NOOP)
        self._glance: tuple[int, float] = (0, 0.0)
        self._started = False

    def instruct(self, instruction: Instruction) -> None:
        """Starts on an instruction given as structure (as if heard and parsed)."""
        if not isinstance(instruction, Instruction):
            raise ValueError(f"instruct: need an Instruction, got {type(instruction).__name__}")
        self.instruction = instruction
        lo, hi = self.config.reaction_delay_steps
        self._delay = int(self.rng.integers(lo, hi + 1))
        self._plan = None
        self._started = False

    @property
    def busy(self) -> bool:
        """Returns whether the solver is still working on an instruction."""
        return self.instruction is not None and (self._plan is not None or not self._started)

    def act(self, observation, scene: SceneState) -> AvatarAction:
        """Returns this step's action."""
        self._body.update(observation, scene)
        for text in self._new_words(observation, scene):
            instruction = _parse(text)
            if instruction is not None:
                self.instruct(instruction)
        if self.instruction is None:
            return NOOP
        if self._delay > 0:
            self._delay -= 1
            return NOOP
        if self._plan is None and not self._started:
            self._plan, self._started = self._play(self.instruction), True
        if self._plan is None:
            return NOOP
        try:
            action = next(self._plan)
        except StopIteration:
            self._plan = None
            return NOOP
        return self._perturbed(action)

    # ------------------------------------------------------------------------------------------ hearing
    def _new_words(self, observation, scene: SceneState) -> list[str]:
        """Returns what the other player said since the last call (from the transcript, else `heard`)."""
        if scene.transcript:
            new = [t for step, who, t in scene.transcript if who != self.role and step > self._heard_upto]
            self._heard_upto = scene.transcript[-1][0]
            return new
        return [observation.heard] if observation.heard else []

    # ------------------------------------------------------------------------------------------ noise
    def _perturbed(self, action: AvatarAction) -> AvatarAction:
        """Returns the expert's action, or a DART perturbation of it; grabs and words always go through."""
        cfg, rng = self.config, self.rng
        if action.grab or action.say:
            self._burst = (0, NOOP)
            return action
        left, noisy = self._burst
        if left == 0 and cfg.noise_probability > 0 and rng.random() < cfg.noise_probability:
            lo, hi = cfg.noise_steps
            look = tuple(float(v) for v in rng.uniform(-cfg.noise_look, cfg.noise_look, size=2))
            noisy = AvatarAction(move=int(rng.integers(0, 9)), look=look)
            left = int(rng.integers(lo, hi + 1))
        if left > 0:
            self._burst = (left - 1, noisy)
            return noisy
        g_left, dx = self._glance
        if g_left == 0 and cfg.glance_probability > 0 and rng.random() < cfg.glance_probability:
            lo, hi = cfg.glance_steps
            g_left, dx = int(rng.integers(lo, hi + 1)), float(rng.choice([-0.5, 0.5]))
        if g_left > 0:
            self._glance = (g_left - 1, dx)
            return AvatarAction(move=action.move, look=(dx, action.look[1]))
        return action

    # ------------------------------------------------------------------------------------------ plans
    def _play(self, ins: Instruction):
        body = self._body
        if ins.is_question:
            yield from self._answer(ins)
            return
        plans = {**self._plans(), "two_in_a_row": self._two_in_a_row, "freestyle": self._freestyle}
        done = yield from plans[ins.kind](ins)
        if not done:  # nothing matched, or every try failed: look around, as a puzzled person would
            yield from skills.scan(body, 60, float(self.rng.choice([-0.5, 0.5])))
        yield from skills.wait(body, 0)

    def _keys(self, ref: Ref | None) -> list[str]:
        """Returns what a reference can mean, nearest to the solver first."""
        if ref is None:
            return []
        scene, (x, y) = self._body.scene, self._body.pos
        return sorted(matches(ref, scene), key=lambda k: distance_to(scene, x, y, k))

    def _go(self, ins: Instruction):
        keys = self._keys(ins.target)
        for attempt in range(self.config.max_attempts):
            if not keys:
                return False
            key = keys[attempt % len(keys)]
            e = entity(self._body.scene, key)
            if isinstance(e, SceneFurniture) or hasattr(e, "aabb_min_m"):
                lo, hi = placing.footprint(e)
                goal = Goal(lo, hi, ARRIVE_M)
            else:
                goal = Goal.point(e.pos_m[0], e.pos_m[1], ARRIVE_M)
            if (yield from skills.navigate(self._body, goal)):
                yield from skills.look_at(self._body, _point3(e), 15)
                return True
        return False

    def _lift(self, ins: Instruction):
        for key in self._keys(ins.target)[: self.config.max_attempts]:
            index = int(key.split(":")[1])
            if (yield from skills.fetch(self._body, index)) and (yield from skills.lift(self._body, index)):
                yield from skills.wait(self._body, 90)  # hold it up for the setter to see
                return True
            if self._body.obs.held >= 0:
                yield from skills.drop(self._body)
        return False

    def _carry_and_place(self, keys: list[str], placed, targets_of, tolerance_m: float):
        """Fetches an X and places it by `targets_of(scene, held)` until `placed(scene, index)` holds."""
        body = self._body
        for attempt in range(self.config.max_attempts):
            if not keys:
                return False
            key = keys[attempt % len(keys)] if attempt < 2 else keys[0]
            index = int(key.split(":")[1])
            if placed(body.scene, index):
                return True
            if not (yield from skills.fetch(body, index)):
                continue
            held = body.scene.objects[index]
            targets = targets_of(body.scene, held)
            stands = placing.stand_points(
                body.grid(), body.scene, self.role, targets, body.hold_m, self.motor.pitch_limit_rad
            )
            yield from skills.place(body, index, stands, tolerance_m)
            yield from skills.drop(body)
            if placed(body.scene, index):
                return True
        return False

    def _pair(self, ins: Instruction) -> tuple[list[str], str | None]:
        """Returns the X keys (nearest first) and the Y nearest to the nearest X."""
        xs, ys = self._keys(ins.target), self._keys(ins.reference)
        scene = self._body.scene
        best = None
        for x in xs[:4]:
            for y in ys:
                if y == x:
                    continue
                cost = distance_to(scene, *self._body.pos, x) + distance_to(scene, *_xy(entity(scene, x)), y)
                if best is None or cost < best[0]:
                    best = (cost, x, y)
        if best is None:
            return [], None
        return [best[1]] + [x for x in xs if x != best[1]], best[2]

    def _position(self, ins: Instruction):
        xs, y = self._pair(ins)
        near = lambda s, i: distance_to(s, *_xy(s.objects[i]), y) <= NEAR_OK_M  # noqa: E731
        return (yield from self._carry_and_place(xs, near, lambda s, h: placing.near_targets(s, y, h), 0.12))

    def _put_on(self, ins: Instruction):
        xs, y = self._pair(ins)

        def on(scene: SceneState, i: int) -> bool:
            support = entity(scene, y)
            o = scene.objects[i]
            return (
                rests_on(o, support) if isinstance(support, SceneFurniture) else rests_on_object(o, support)
            )

        return (yield from self._carry_and_place(xs, on, lambda s, h: placing.on_targets(s, y, h), 0.08))

    def _put_under(self, ins: Instruction):
        xs, y = self._pair(ins)
        under = lambda s, i: is_under(s.objects[i], entity(s, y))  # noqa: E731
        return (yield from self._carry_and_place(xs, under, lambda s, h: placing.under_targets(s, y, h), 0.1))

    def _bring(self, ins: Instruction):
        xs = self._keys(ins.target)

        def near_setter(scene: SceneState, i: int) -> bool:
            return math.dist(_xy(scene.objects[i]), scene.avatars["setter"].pos_m) <= NEAR_OK_M

        def beside_setter(scene: SceneState, held):
            sx, sy = scene.avatars["setter"].pos_m
            mx, my = scene.avatars[self.role].pos_m
            bearing = math.atan2(my - sy, mx - sx)
            out = []
            for k in (0, 1, -1, 2, -2):  # the side facing the solver first
                a = bearing + k * math.pi / 6
                x, y = sx + 0.6 * math.cos(a), sy + 0.6 * math.sin(a)
                if placing.floor_free(scene, x, y, 0.2):
                    out += placing.floor_targets(scene, x, y, held)
            return out

        return (yield from self._carry_and_place(xs, near_setter, beside_setter, 0.15))

    def _touch(self, ins: Instruction):
        body = self._body
        xs, y = self._pair(ins)
        for attempt in range(self.config.max_attempts if xs else 0):
            index = int(xs[attempt % 2 % len(xs)].split(":")[1])  # the nearest X, or the next one
            if not (yield from skills.fetch(body, index)):
                continue
            # Targets from where Y is now: a pushed Y has moved since the last try.
            targets = placing.touch_targets(body.scene, y, body.scene.objects[index])
            stands = placing.stand_points(
                body.grid(), body.scene, self.role, targets, body.hold_m, self.motor.pitch_limit_rad
            )
            if (yield from skills.touch(body, index, y, stands)):
                yield from skills.wait(body, 30)
                return True
        return False

    def _row(self, ins: Instruction):
        body, scene = self._body, self._body.scene
        chosen: list[int] = []
        for ref in ins.members:
            keys = [k for k in self._keys(ref) if int(k.split(":")[1]) not in chosen]
            if not keys:
                return False
            chosen.append(int(keys[0].split(":")[1]))
        spots = _row_spots(scene, body.pos, len(chosen), self.rng)
        if spots is None:
            return False
        for index, (x, y) in zip(chosen, spots, strict=True):

            def at(s: SceneState, i: int, x: float = x, y: float = y) -> bool:
                return math.hypot(s.objects[i].centre_m[0] - x, s.objects[i].centre_m[1] - y) < 0.12

            yield from self._carry_and_place(
                [f"object:{index}"], at, lambda s, h, x=x, y=y: placing.floor_targets(s, x, y, h), 0.06
            )
        return True

    def _push(self, ins: Instruction):
        body = self._body
        xs = self._keys(ins.target)
        if not xs:
            return False
        x = int(xs[0].split(":")[1])
        start = _xy(body.scene.objects[x])
        if ins.reference is not None:
            tools = [k for k in self._keys(ins.reference) if k not in xs]
        else:  # any other object will do: the nearest one standing free
            tools = [k for k in self._keys(Ref("object")) if k not in xs]
        for attempt in range(self.config.max_attempts if tools else 0):
            tool = int(tools[attempt % 2 % len(tools)].split(":")[1])
            # Grabbed from afar, the tool is held far out, low enough to press an object on the floor.
            if not (yield from skills.fetch(body, tool, radius_m=PUSH_GRAB_M)):
                continue
            scene = body.scene
            directions = spots.push_directions(scene, scene.objects[x], body.pos)
            targets = placing.push_targets(scene, f"object:{x}", scene.objects[tool], directions)
            stands = placing.stand_points(
                body.grid(), scene, self.role, targets, body.hold_m, self.motor.pitch_limit_rad
            )
            if (yield from skills.push(body, tool, x, stands, start, PUSH_GOAL_M)):
                yield from skills.wait(body, 15)
                return True
        return False

    def _arrange(self, ins: Instruction):
        body = self._body
        chosen: list[int] = []
        for ref in ins.members:
            keys = [k for k in self._keys(ref) if int(k.split(":")[1]) not in chosen]
            if not keys:
                return False
            chosen.append(int(keys[0].split(":")[1]))
        objects = [body.scene.objects[i] for i in chosen]
        places = spots.shape_spots(body.scene, body.pos, ins.arrangement, objects, self.rng)
        if places is None:
            return False

        def at(s: SceneState, i: int, x: float, y: float) -> bool:
            return math.hypot(s.objects[i].centre_m[0] - x, s.objects[i].centre_m[1] - y) < SPOT_OK_M / 2

        def clear_of_others(s: SceneState, h, x: float, y: float):
            # Stand and approach away from the other spots: reaching over them knocks what is set down.
            others = [p for p in places if p != (x, y)]
            return [
                (point, u)
                for point, u in placing.floor_targets(s, x, y, h)
                if all(
                    math.dist((x + u[0] * d, y + u[1] * d), p) > 0.45
                    for d in (0.3, 0.7, 1.1, 1.5)
                    for p in others
                )
            ]

        for _ in range(3):  # set each down, then again any that a later one knocked away
            for index, (x, y) in zip(chosen, places, strict=True):
                if math.dist(_xy(body.scene.objects[index]), (x, y)) < SPOT_OK_M:
                    continue
                yield from self._carry_and_place(
                    [f"object:{index}"],
                    lambda s, i, x=x, y=y: at(s, i, x, y),
                    lambda s, h, x=x, y=y: clear_of_others(s, h, x, y) or placing.floor_targets(s, x, y, h),
                    0.06,
                )
        return True

    def _two_in_a_row(self, ins: Instruction):
        done = True
        # On to the second even when the first fell short of the plan: the judge decides.
        for step in ins.steps:
            if step.is_question:
                yield from self._answer(step)
                continue
            done = (yield from self._play_step(step)) and done
        return done

    def _plans(self) -> dict:
        """Returns the plan of each single-game kind (a step of two in a row is one of these)."""
        return {
            "go": self._go,
            "lift": self._lift,
            "position": self._position,
            "put_on": self._put_on,
            "put_under": self._put_under,
            "bring": self._bring,
            "touch": self._touch,
            "row": self._row,
            "position_yourself": self._position_yourself,
            "push": self._push,
            "arrange": self._arrange,
        }

    def _play_step(self, ins: Instruction):
        return (yield from self._plans()[ins.kind](ins))

    def _freestyle(self, ins: Instruction):
        """Plays with the X as a person might: picks it up, walks about with it, holds it up, puts it down."""
        body = self._body
        keys = self._keys(ins.target)
        if not keys or not (yield from skills.fetch(body, int(keys[0].split(":")[1]))):
            return False
        index = int(keys[0].split(":")[1])
        x, y = body.pos
        grid = body.grid()
        for _ in range(20):
            a, r = self.rng.uniform(-math.pi, math.pi), self.rng.uniform(1.0, 2.5)
            gx, gy = x + r * math.cos(a), y + r * math.sin(a)
            if grid.free(gx, gy):
                yield from skills.navigate(body, Goal.point(gx, gy, 0.3), pitch_to=None, ignore={index})
                break
        yield from skills.lift(body, index)
        yield from skills.wait(body, 30)
        yield from skills.drop(body)
        return True

    def _position_yourself(self, ins: Instruction):
        body = self._body
        if ins.reference is not None:
            return (yield from self._go(Instruction("go", target=ins.reference)))
        setter = body.scene.avatars["setter"]
        offset = {
            "near": None,
            "in_front_of": 0.0,
            "left_of": math.pi / 2,
            "behind": math.pi,
            "right_of": -math.pi / 2,
        }
        angle = offset[ins.relation or "near"]
        if angle is None:
            goal = Goal.point(*setter.pos_m, 0.8)
        else:
            a = setter.yaw_rad + angle
            goal = Goal.point(setter.pos_m[0] + 1.2 * math.cos(a), setter.pos_m[1] + 1.2 * math.sin(a), 0.35)
        if not (yield from skills.navigate(body, goal)):
            return False
        yield from skills.face(body, setter.pos_m)
        return True

    def _answer(self, ins: Instruction):
        body, cfg = self._body, self.config
        keys = self._keys(ins.target) if ins.target is not None and ins.target.category != "landmark" else []
        if ins.kind == "say_what_you_see":
            yield from self._say_what_you_see()
            return
        if ins.kind == "describe_location":
            yield from self._describe_location(keys)
            return
        if ins.kind == "colour":
            lo, hi = cfg.answer_delay_steps
            steps = int(self.rng.integers(lo, hi + 1))
            if keys:
                e = entity(body.scene, keys[0])
                yield from skills.look_at(body, _point3(e), steps)
                yield from self._look_until_seen(keys[0])
                if not self._in_view(keys[0]):
                    # Hidden from here (behind furniture, on a shelf's far side): walk up to it and look
                    # again, so the answer is given with the thing in view.
                    yield from skills.navigate(body, Goal.point(*_xy(e), COLOUR_LOOK_M))
                    yield from self._look_until_seen(keys[0])
                text = self._answer_words("colour", e.colour)
            else:
                yield from skills.scan(body, steps, 0.5)
                text = "i can't see one"
        else:
            # Existence and count: look around first, so that the answer follows from what the view showed
            # (a learner cloning these episodes can only learn an answer its camera gave it grounds for):
            # "yes" as soon as an X has been in view a moment, otherwise the answer after a full turn.
            seen = yield from self._survey(keys, stop_when_seen=ins.kind == "existence")
            value = bool(keys) if ins.kind == "existence" else len(keys)
            if ins.kind == "existence" and seen:
                value = True
            text = self._answer_words(ins.kind, value)
        yield AvatarAction(say=text)

    def _answer_words(self, kind: str, value) -> str:
        """The answer in `SolverConfig.answer_form`; both forms draw the phrase, so both play alike."""
        text = bindings.answer_text(kind, value, self.rng)
        return answer_word(kind, value) if self.config.answer_form == "word" else text

    def _say_what_you_see(self):
        """Looks at the nearest thing in view (turning until something is), then names what it sees."""
        body, cfg = self._body, self.config
        for _ in range(120):
            if body.obs.visible or body.obs.visible_furniture:
                break
            yield AvatarAction(look=(0.5, body.motor.pitch(body.obs.pose.pitch_rad, math.radians(-10))))
        lo, hi = cfg.answer_delay_steps
        if body.obs.visible:
            cam = body.obs.pose.camera_pos_m
            nearest = min(body.obs.visible, key=lambda i: math.dist(cam, body.scene.objects[i].centre_m))
            yield from skills.look_at(
                body, body.scene.objects[nearest].centre_m, int(self.rng.integers(lo, hi + 1))
            )
        # Name only what is in view now and was a step ago: the judge reads the view the words are said in.
        before = (set(body.obs.visible), set(body.obs.visible_furniture))
        yield AvatarAction()
        visible = tuple(i for i in body.obs.visible if i in before[0])
        furniture = tuple(i for i in body.obs.visible_furniture if i in before[1])
        text = talk.seen_answer(body.scene, visible, furniture, self.rng) or "i cant see anything"
        yield AvatarAction(say=text)

    def _describe_location(self, keys: list[str]):
        """Looks at the X (walking up when it is hidden), then says one thing true of where it is."""
        body, cfg = self._body, self.config
        lo, hi = cfg.answer_delay_steps
        text = None
        if keys:
            key = keys[0]
            e = entity(body.scene, key)
            yield from skills.look_at(body, _point3(e), int(self.rng.integers(lo, hi + 1)))
            yield from self._look_until_seen(key)
            if not self._in_view(key):
                yield from skills.navigate(body, Goal.point(*_xy(e), COLOUR_LOOK_M))
                yield from self._look_until_seen(key)
            text = talk.location_answer(body.scene, key, self.rng)
        else:
            yield from skills.scan(body, int(self.rng.integers(lo, hi + 1)), 0.5)
        yield AvatarAction(say=text or "i dont know where it is")

    def _look_until_seen(self, key: str, max_steps: int = 60):
        """Turns the view toward an entity until it is in view near the middle (or `max_steps` pass)."""
        body = self._body
        point = _point3(entity(body.scene, key))
        for _ in range(max_steps):
            look, error = body.motor.aim(body.obs.pose, point)
            if self._in_view(key) and error < AIMED_RAD:
                return True
            yield AvatarAction(look=look)
        return self._in_view(key)

    def _in_view(self, key: str) -> bool:
        """Returns whether an entity key is in view now (an object unoccluded, a furniture item)."""
        kind, index = key.split(":")
        obs = self._body.obs
        return int(index) in (obs.visible if kind == "object" else obs.visible_furniture)

    def _survey(self, keys: list[str], stop_when_seen: bool):
        """Turns one full circle on the spot (stopping early once a key has been in view for
        `recognise_steps` steps, if asked); returns whether any key was in view."""
        body, cfg = self._body, self.config
        direction = float(self.rng.choice([-1.0, 1.0]))
        pitch = math.radians(cfg.survey_pitch_deg)
        wanted = set(keys)
        in_view = 0
        turned, last_yaw = 0.0, body.obs.pose.yaw_rad
        # A perturbation can replace some of the turn: the circle is measured, with a cap for safety.
        limit = int(4 * math.tau / (cfg.survey_look * body.motor.yaw_step_rad))
        seen = False
        for _ in range(limit):
            view = {f"object:{i}" for i in body.obs.visible} | {
                f"furniture:{i}" for i in body.obs.visible_furniture
            }
            if wanted & view:
                seen, in_view = True, in_view + 1
                if stop_when_seen and in_view >= cfg.recognise_steps:
                    return True
            else:
                in_view = 0
            yaw = body.obs.pose.yaw_rad
            turned -= direction * wrap(yaw - last_yaw)  # look dx > 0 lowers yaw; glances turn back a bit
            last_yaw = yaw
            if turned >= math.tau:
                return seen
            yield AvatarAction(
                look=(direction * cfg.survey_look, body.motor.pitch(body.obs.pose.pitch_rad, pitch))
            )
        return seen


def _parse(text: str) -> Instruction | None:
    # The setter's words come from outside this program (a person, or a policy): whatever they are, a
    # parser failure must not end a demonstration; the solver treats them as words it did not understand.
    try:
        return bindings.parse(text)
    except Exception:  # noqa: BLE001
        return None


def _xy(e) -> tuple[float, float]:
    return (e.centre_m[0], e.centre_m[1]) if hasattr(e, "centre_m") else (e.pos_m[0], e.pos_m[1])


def _point3(e) -> tuple[float, float, float]:
    if hasattr(e, "centre_m"):
        return e.centre_m
    if hasattr(e, "aabb_min_m"):
        return tuple((a + b) / 2 for a, b in zip(e.aabb_min_m, e.aabb_max_m, strict=True))
    return e.pos_m


def _row_spots(scene: SceneState, pos, n: int, rng: np.random.Generator, spacing_m: float = 0.6):
    """Returns n free floor points on a line near `pos`, or None."""
    best = None
    for _ in range(200):
        x, y = pos[0] + rng.uniform(-2.5, 2.5), pos[1] + rng.uniform(-2.5, 2.5)
        a = rng.uniform(0, math.pi)
        points = [(x + k * spacing_m * math.cos(a), y + k * spacing_m * math.sin(a)) for k in range(n)]
        if not all(placing.floor_free(scene, px, py, 1.0) for px, py in points):
            continue
        clear = all(
            math.hypot(o.centre_m[0] - px, o.centre_m[1] - py) > 0.35
            for o in scene.objects
            for px, py in points
        )
        if clear:
            d = math.dist(pos, points[0])
            if best is None or d < best[0]:
                best = (d, points)
    return None if best is None else best[1]
