"""Closed-loop skills of a scripted avatar: walk somewhere, grab an object, lift it, put it down.

Each skill is a generator that yields one `AvatarAction` per step and reads the step's observation and
scene from a shared `Body` before each yield returns; it returns True on success. Skills never assume an
action happened (noise may have replaced it): every decision is taken from the state actually observed.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from sim.actions import AvatarAction
from sim.mjcf import EYE_HEIGHT_M
from sim.scene import SceneObject, SceneState
from sim.scripted.motor import BACK, FORWARD, Motor, hold_reach_m, pitch_for_height, strafe, wrap
from sim.scripted.navigation import Goal, OccupancyGrid, plan_path

Skill = Iterator[AvatarAction]
CARRY_PITCH_RAD = math.radians(5.0)
"""View pitch while carrying: the object rides at eye height, above tables and beds."""
_REPLAN_STEPS = 60
_STUCK_STEPS = 20


class Body:
    """What a scripted avatar knows this step, and the room's occupancy grid (cached per room)."""

    def __init__(self, role: str, motor: Motor, rng: np.random.Generator, hold_range_m: tuple[float, float]):
        self.role, self.motor, self.rng = role, motor, rng
        self.hold_range_m = hold_range_m
        self.obs = None
        self.scene: SceneState | None = None
        self.hold_m = hold_range_m[1]
        """Hold distance of the object in hand, as the world fixed it at the grab."""
        self.watch_fetch = False
        """`fetch` keeps its object in view and grabs it on sight (`SolverConfig.fetch` "watch")."""
        self._grid: OccupancyGrid | None = None
        self._grid_key = None

    def update(self, obs, scene: SceneState) -> None:
        """Stores this step's observation and scene."""
        self.obs, self.scene = obs, scene

    @property
    def pos(self) -> tuple[float, float]:
        """Returns the base position."""
        return self.obs.pose.pos_m

    def grid(self) -> OccupancyGrid:
        """Returns the occupancy grid of the current room."""
        s = self.scene
        key = (s.room_size_m, s.notch_m, s.furniture, s.landmarks)  # tuples compare by identity first
        if self._grid is None or key != self._grid_key:
            self._grid, self._grid_key = OccupancyGrid(s), key
        return self._grid


def wait(body: Body, steps: int, look: tuple[float, float] = (0.0, 0.0)) -> Skill:
    """Stands still (optionally turning) for some steps."""
    for _ in range(steps):
        yield AvatarAction(look=look)
    return True


def look_at(body: Body, point, steps: int) -> Skill:
    """Turns the view toward a 3D point for some steps."""
    for _ in range(steps):
        look, _ = body.motor.aim(body.obs.pose, point)
        yield AvatarAction(look=look)
    return True


def face(body: Body, point, pitch_rad: float | None = None, max_steps: int = 60) -> Skill:
    """Turns in place until facing a floor point (and at `pitch_rad`, if given)."""
    for _ in range(max_steps):
        pose = body.obs.pose
        heading = math.atan2(point[1] - pose.pos_m[1], point[0] - pose.pos_m[0])
        dy = 0.0 if pitch_rad is None else body.motor.pitch(pose.pitch_rad, pitch_rad)
        pitch_ok = pitch_rad is None or abs(pitch_rad - pose.pitch_rad) < 0.05
        if abs(wrap(heading - pose.yaw_rad)) < 0.08 and pitch_ok:
            return True
        yield AvatarAction(look=(body.motor.turn(pose.yaw_rad, heading), dy))
    return False


def navigate(
    body: Body, goal: Goal, pitch_to: float | None = 0.0, ignore=frozenset(), max_steps: int = 900
) -> Skill:
    """Walks along an A* path until `goal` is reached; returns False if it cannot get there."""
    path: list[tuple[float, float]] = []
    since_plan, history = _REPLAN_STEPS, []
    for _ in range(max_steps):
        pos = body.pos
        if goal.reached(*pos):
            return True
        history.append(pos)
        if len(history) > _STUCK_STEPS and math.dist(history[-_STUCK_STEPS], pos) < 0.1:
            history.clear()  # pushed against something: sidestep, then plan afresh
            move = strafe(float(body.rng.choice([math.pi / 2, -math.pi / 2, math.pi])))
            for _ in range(int(body.rng.integers(4, 10))):
                yield AvatarAction(move=move)
            since_plan = _REPLAN_STEPS
        if since_plan >= _REPLAN_STEPS or not path:
            grid = body.grid()
            path = plan_path(grid, pos, goal, grid.soft_costs(body.scene, body.role, frozenset(ignore)))[1:]
            since_plan = 0
            if not path:
                return False
        since_plan += 1
        while len(path) > 1 and math.dist(pos, path[0]) < 0.3:
            path.pop(0)
        if len(path) == 1 and math.dist(pos, path[0]) < 0.07:
            return goal.reached(*pos)  # the closest reachable point, short of the goal
        yield body.motor.walk(body.obs.pose, path[0], last=len(path) == 1, pitch_to=pitch_to)
    return False


def grab(body: Body, index: int, max_steps: int = 90) -> Skill:
    """Aims the reticle at an object within reach and grabs it; returns whether it is held."""
    motor, aligned = body.motor, 0
    for t in range(max_steps):
        obs = body.obs
        if obs.held == index:
            return True
        if obs.held >= 0:
            yield AvatarAction(grab=True)  # holding the wrong thing: let go
            continue
        if obs.grasp_target == index:
            yield AvatarAction(grab=True)
            continue
        o = body.scene.objects[index]
        # Aim at the box centre first, then at points around it (an edge may be what peeks out).
        point = np.array(o.centre_m)
        if aligned > 6:
            half = (np.array(o.aabb_max_m) - np.array(o.aabb_min_m)) / 2
            point = point + half * body.rng.uniform(-0.6, 0.6, size=3)
        look, err = motor.aim(obs.pose, point)
        cam = obs.pose.camera_pos_m
        dist = math.dist(cam, o.centre_m)
        horizontal = math.hypot(o.centre_m[0] - cam[0], o.centre_m[1] - cam[1])
        steep = math.atan2(cam[2] - o.centre_m[2], max(horizontal, 1e-6)) > motor.pitch_limit_rad - 0.05
        move = 0
        if err < 0.15:
            aligned += 1
            if dist > 1.8:
                move = FORWARD
            elif steep or (aligned > 20 and t % 8 < 2):
                move = BACK
        yield AvatarAction(move=move, look=look)
    return body.obs.held == index


def _watching(body: Body, walk: Skill, index: int) -> Skill:
    """Runs `walk` (toward object `index`) with the view pitched to keep the object in it, and grabs instead
    of its step whenever the object is the grasp target; returns whether the object is held (the walk's own
    result is dropped). A grab that did not take (the step's actions were someone else's, as when the expert
    only labels an agent's states) leaves the walk to go on from there."""
    while body.obs.held != index:
        if body.obs.held < 0 and body.obs.grasp_target == index:
            yield AvatarAction(grab=True)
            continue
        try:
            action = next(walk)
        except StopIteration:
            return False
        (_, dy), _ = body.motor.aim(body.obs.pose, body.scene.objects[index].centre_m)
        yield replace(action, look=(action.look[0], dy))
    walk.close()
    return True


def fetch(body: Body, index: int, attempts: int = 4, radius_m: float = 0.8) -> Skill:
    """Walks to an object and grabs it from about `radius_m` away on the first try (the hold distance is
    the grab distance: a far grab holds it far out, low enough to reach the floor); returns whether it is
    held."""
    for attempt in range(attempts):
        if body.obs.held == index:
            break
        o = body.scene.objects[index]
        radius = radius_m if attempt == 0 else float(body.rng.uniform(0.45, 1.1))
        walk = navigate(body, Goal.point(o.centre_m[0], o.centre_m[1], radius), ignore={index})
        yield from (_watching(body, walk, index) if body.watch_fetch else walk)
        if (yield from grab(body, index)):
            break
        move = strafe(float(body.rng.uniform(-math.pi, math.pi)))  # try another angle
        for _ in range(int(body.rng.integers(5, 15))):
            yield AvatarAction(move=move)
    if body.obs.held != index:
        return False
    o = body.scene.objects[index]
    lo, hi = body.hold_range_m
    body.hold_m = min(hi, max(lo, math.dist(body.obs.pose.camera_pos_m, o.centre_m)))
    return (yield from raise_clear(body, index))


def raise_clear(body: Body, index: int, max_steps: int = 60) -> Skill:
    """Brings the object in hand up to carrying height, backing away if it is caught under something."""
    reach = hold_reach_m(body.hold_m)
    for _ in range(max_steps):
        if body.obs.held != index:
            return False
        pose = body.obs.pose
        expected = EYE_HEIGHT_M + reach * math.sin(pose.pitch_rad)
        caught = body.scene.objects[index].centre_m[2] < expected - 0.2
        if abs(pose.pitch_rad - CARRY_PITCH_RAD) < 0.05 and not caught:
            return True
        look = (0.0, body.motor.pitch(pose.pitch_rad, CARRY_PITCH_RAD, gain=0.5))
        yield AvatarAction(move=BACK if caught else 0, look=look)
    return body.obs.held == index


def lift(body: Body, index: int, height_m: float = 1.15, max_steps: int = 90) -> Skill:
    """Looks up with the object in hand until its bottom is above `height_m`."""
    for _ in range(max_steps):
        if body.obs.held != index:
            return False
        if body.scene.objects[index].aabb_min_m[2] > height_m:
            return True
        yield AvatarAction(look=(0.0, 1.0))
    return False


def drop(body: Body, settle_steps: int = 20) -> Skill:
    """Lets go of the held object and watches it settle."""
    if body.obs.held >= 0:
        yield AvatarAction(grab=True)
    yield from wait(body, settle_steps)
    return True


def place(body: Body, index: int, stands, tolerance_m: float, max_steps: int = 240) -> Skill:
    """Carries the held object to a stand point and moves it over a target point, then drops it.

    `stands` is what `sim.scripted.placing.stand_points` returns: (target point, stand point, approach
    point), best first. Returns whether the object was let go within tolerance of the target.
    """
    if not stands or body.obs.held != index:
        return False
    target, stand, approach = stands[0]
    reach = hold_reach_m(body.hold_m)
    pitch = pitch_for_height(target[2], reach, body.motor.pitch_limit_rad * 0.95)
    yield from navigate(body, Goal.point(*approach, 0.15), pitch_to=CARRY_PITCH_RAD, ignore={index})
    yield from face(body, target, pitch_rad=pitch)
    settled, last_c, last_pos = 0, None, None
    for t in range(max_steps):
        if body.obs.held != index:
            return False
        pose = body.obs.pose
        c = body.scene.objects[index].centre_m
        still = last_c is not None and math.dist(c, last_c) < 0.01 and math.dist(pose.pos_m, last_pos) < 0.005
        last_c, last_pos = c, pose.pos_m
        ex, ey = target[0] - c[0], target[1] - c[1]
        forward = ex * math.cos(pose.yaw_rad) + ey * math.sin(pose.yaw_rad)
        heading = math.atan2(target[1] - pose.pos_m[1], target[0] - pose.pos_m[0])
        wanted = pitch + float(np.clip(0.8 * (target[2] - c[2]), -0.2, 0.2))
        look = (body.motor.turn(pose.yaw_rad, heading), body.motor.pitch(pose.pitch_rad, wanted))
        close = math.hypot(ex, ey) < tolerance_m and abs(target[2] - c[2]) < 0.1
        settled = settled + 1 if close and still else 0
        if settled >= 3:  # let go only when nothing moves: a swinging object flies off
            yield AvatarAction(grab=True)
            return True
        move = 0
        if not close and (abs(forward) > 0.15 or t % 3 == 0):  # pulse the keys for fine steps
            move = FORWARD if forward > 0.03 else BACK if forward < -0.03 else 0
        yield AvatarAction(move=move, look=look)
    return False


def touch(body: Body, index: int, key: str, stands, max_steps: int = 240) -> Skill:
    """Pushes the held object toward a target point until it touches the entity `key`."""
    if not stands or body.obs.held != index:
        return False
    target, _, approach = stands[0]
    reach = hold_reach_m(body.hold_m)
    pitch = pitch_for_height(target[2], reach, body.motor.pitch_limit_rad * 0.95)
    yield from navigate(body, Goal.point(*approach, 0.15), pitch_to=CARRY_PITCH_RAD, ignore={index})
    yield from face(body, target, pitch_rad=pitch)
    mine = f"object:{index}"
    for _ in range(max_steps):
        if body.obs.held != index:
            return False
        if body.scene.touching(mine, key):
            return True
        pose = body.obs.pose
        heading = math.atan2(target[1] - pose.pos_m[1], target[0] - pose.pos_m[0])
        look = (body.motor.turn(pose.yaw_rad, heading), body.motor.pitch(pose.pitch_rad, pitch))
        yield AvatarAction(move=FORWARD if abs(wrap(heading - pose.yaw_rad)) < 0.2 else 0, look=look)
    return False


def push(
    body: Body, index: int, other: int, stands, start_xy, distance_m: float, max_steps: int = 300
) -> Skill:
    """Shoves object `other` with the held object until, on one step, its centre is `distance_m` or more
    from `start_xy` and the held object touches it (what `sim.tasks.Push` judges).

    `stands` as for `place` (the first target is on `other`'s near side); the pusher then walks at the
    object's current centre, so a shove that sends it sliding or turns it aside is followed up. Returns
    whether it got there.
    """
    if not stands or body.obs.held != index:
        return False
    target, _, approach = stands[0]
    reach = hold_reach_m(body.hold_m)
    pitch = pitch_for_height(target[2], reach, body.motor.pitch_limit_rad * 0.95)
    yield from navigate(body, Goal.point(*approach, 0.15), pitch_to=CARRY_PITCH_RAD, ignore={index, other})
    yield from face(body, target, pitch_rad=pitch)
    for t in range(max_steps):
        if body.obs.held != index:
            return False
        o, mine = body.scene.objects[other], body.scene.objects[index]
        touching = body.scene.touching(f"object:{index}", f"object:{other}")
        if touching and math.dist(o.centre_m[:2], start_xy) >= distance_m:
            return True
        pose = body.obs.pose
        heading = math.atan2(o.centre_m[1] - pose.pos_m[1], o.centre_m[0] - pose.pos_m[0])
        look = (body.motor.turn(pose.yaw_rad, heading), body.motor.pitch(pose.pitch_rad, pitch))
        # Close to it, pulse the key (a step in three): a shove at walking speed sends a light object flying.
        close = math.dist(o.centre_m[:2], mine.centre_m[:2]) < 0.5
        go = abs(wrap(heading - pose.yaw_rad)) < 0.25 and (not close or t % 3 == 0)
        yield AvatarAction(move=FORWARD if go else 0, look=look)
    return False


def scan(body: Body, steps: int, rate: float) -> Skill:
    """Turns on the spot, looking around (the solver's answer to words it cannot act on)."""
    for _ in range(steps):
        yield AvatarAction(look=(rate, body.motor.pitch(body.obs.pose.pitch_rad, 0.0)))
    return True


def held_object(body: Body) -> SceneObject | None:
    """Returns the object in hand, if any."""
    return body.scene.objects[body.obs.held] if body.obs.held >= 0 else None
