"""Where a probe episode went wrong: a failure funnel from the simulator's privileged state.

`ProbeFunnel` watches one probe episode step by step (what the solver sees, how close it gets, what its
grasp would take, what it holds, what it says) and names the stage it stopped at. The stages follow the
order a solver must get through them (issue 25, "First, see where episodes fail"):

- Go: never saw the X / saw it but never came within 1 m (the task's own radius) / success.
- Lift and Position: never saw an X / saw one but never came within `APPROACH_M` / approached but no X was
  ever the grasp target / aimed but never grabbed / grabbed only objects that are not an X / held an X but
  never above 1 m (Lift) or never got an X near a Y (Position) / success.
- Colour, Existence and Count: never answered / answered a word of the wrong kind ("yes" to a colour
  question: `parse_answer` reads None) / an answer of the right kind, but wrong / success.

An episode's stage is the first unmet milestone after the deepest one it reached, so holding an X outranks
having aimed at one. A grab of a non-X counts only when no X was ever held: it is the step past aiming that
went wrong (for Lift it is also what lost the episode). Milestones count from the instruction on: what the
solver did before it knew the X does not say whether it can find one. Landmarks (door, window, wall shelf)
are not ray-tested for sight (`AvatarObservation.visible` lists objects, `visible_furniture` furniture), so
a Go to a landmark cannot be "never_saw" and its `saw_referent` is None.

Lift and Position also measure the aim (`ProbeFunnel.aim`): over the steps the solver stands within
`APPROACH_M` of an X, how close its view came to pointing at one (the angle between the camera's axis and the
ray from the camera to the X's centre, with its yaw and pitch parts), and on how many of those steps an X was
in view. It says whether a "near, never aimed" episode missed by a few degrees or looked elsewhere.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from sim.relations import horizontal_distance_to_box, matches
from sim.scene import SceneState
from sim.tasks import Go, Lift, Position, Question, Task, parse_answer
from sim.tasks.base import solver_answer

if TYPE_CHECKING:
    from sim.world import AvatarObservation

APPROACH_M = 1.5
"""Lift / Position: the solver has approached an X once its base came this close (floor plane) to an X's
footprint. About the furthest a grab reaches: the grasp rays end `SimConfig.reach_m` (2 m) from a camera
some 1.2 m up, which puts a floor object 1.5 m away at their limit."""

MOTOR_STAGES = (
    "never_saw",
    "not_approached",
    "not_aimed",
    "not_grabbed",
    "grabbed_wrong",
    "not_lifted",
    "not_placed",
    "success",
)
"""Every stage of the motor tasks, in funnel order (a task uses a subset: `STAGES`)."""
QUESTION_STAGES = ("no_answer", "wrong_kind", "wrong_answer", "success")
"""Every stage of the questions, in funnel order."""
STAGES: dict[str, tuple[str, ...]] = {
    "go": ("never_saw", "not_approached", "success"),
    "lift": tuple(s for s in MOTOR_STAGES if s != "not_placed"),
    "position": tuple(s for s in MOTOR_STAGES if s != "not_lifted"),
    "colour": QUESTION_STAGES,
    "existence": QUESTION_STAGES,
    "count": QUESTION_STAGES,
}
"""Probe kind -> its stages, in funnel order."""


class ProbeFunnel:
    """Follows one probe episode (call `update` on every observed step) and names its `stage`.

    Cheap by construction: a milestone, once reached, is never tested again, and the tests are set
    lookups except the approach distance (one box distance per X and step) and, while the solver is near an
    X, its aim (a few trigonometric calls per near X): microseconds a step, against ~0.5 ms for the physics
    step alone.
    """

    def __init__(self, task: Task) -> None:
        if task.name not in STAGES:
            raise ValueError(f"ProbeFunnel task: {task.name!r}; allowed: {tuple(STAGES)}")
        self.task = task
        self.saw = False
        """Whether a referent was ever in the solver's view (after the instruction)."""
        self.approached = False
        """Lift / Position: whether the solver came within `APPROACH_M` of an X."""
        self.aimed = False
        """Lift / Position: whether an X was ever the solver's grasp target."""
        self.grabbed = False
        """Lift / Position: whether the solver ever held an X."""
        self.grabbed_wrong = False
        """Lift / Position: whether the solver ever held an object that is not an X."""
        self.near_steps = 0
        """Lift / Position: steps the solver stood within `APPROACH_M` of an X (after the instruction)."""
        self.near_in_view_steps = 0
        """Lift / Position: of `near_steps`, those with an X in the solver's view."""
        # At the closest aim so far: (angle, yaw, pitch, range), radians and metres.
        self._closest: tuple[float, float, float, float] | None = None
        self._keys: tuple[str, ...] | None = None  # the referents' entity keys, resolved on the first scene
        self._objects: frozenset[int] = frozenset()
        self._furniture: frozenset[int] = frozenset()
        self._grabs = isinstance(task, Lift | Position)
        self._scene: SceneState | None = None

    def update(self, scene: SceneState, solver: AvatarObservation | None = None) -> None:
        """Takes in one observed step: its scene and the solver's observation (for the grasp target)."""
        self._scene = scene
        if scene.step < self.task.instruction_step:
            return
        if self._keys is None:
            self._resolve(scene)
        me = scene.avatars["solver"]
        if not self.saw:
            self.saw = not (
                self._objects.isdisjoint(me.visible) and self._furniture.isdisjoint(me.visible_furniture)
            )
        if not self._grabs:
            return
        # A Lift / Position X is a small object: its box, without a key lookup.
        x, y = me.pos_m
        near = [
            scene.objects[i]
            for i in self._objects
            if horizontal_distance_to_box(x, y, scene.objects[i].aabb_min_m, scene.objects[i].aabb_max_m)
            <= APPROACH_M
        ]
        if near:
            self.approached = True
            self.near_steps += 1
            self.near_in_view_steps += not self._objects.isdisjoint(me.visible)
            for obj in near:
                miss = view_miss(me.camera_pos_m, me.yaw_rad, me.pitch_rad, obj.centre_m)
                if self._closest is None or miss[0] < self._closest[0]:
                    self._closest = miss
        if not self.aimed and solver is not None and solver.grasp_target in self._objects:
            self.aimed = True
        if me.held >= 0:
            if me.held in self._objects:
                self.grabbed = True
            else:
                self.grabbed_wrong = True

    def _resolve(self, scene: SceneState) -> None:
        task = self.task
        if isinstance(task, Go | Lift):
            keys = task.targets
        elif isinstance(task, Position):
            keys = task.movers  # the X is what the solver must find, reach and take
        else:  # a question names its X only in the instruction: the room's matches are its referents
            keys = matches(task.instruction.target, scene)
        self._keys = tuple(keys)
        self._objects = frozenset(int(k.partition(":")[2]) for k in keys if k.startswith("object:"))
        self._furniture = frozenset(int(k.partition(":")[2]) for k in keys if k.startswith("furniture:"))

    @property
    def saw_referent(self) -> bool | None:
        """Returns whether the solver ever saw a referent (None where none can be seen: landmarks only, or
        nothing in the room matches, as for "is there a train" in a room without one)."""
        if self._keys is None or not (self._objects or self._furniture):
            return None
        return self.saw

    @property
    def aim(self) -> dict | None:
        """Returns how the solver aimed while near an X (Lift / Position; None where it never came within
        `APPROACH_M`): "near_steps", "in_view_steps", and at its closest aim "closest_deg" (the angle between
        the view axis and the ray to the X's centre), "yaw_deg" and "pitch_deg" (the X's bearing minus the
        view's: + right and + up, as `sim.Playroom.view_bearings`) and "range_m" (camera to the X's
        centre)."""
        if self._closest is None:
            return None
        angle, yaw, pitch, range_m = self._closest
        return {
            "near_steps": self.near_steps,
            "in_view_steps": self.near_in_view_steps,
            "closest_deg": round(math.degrees(angle), 2),
            "yaw_deg": round(math.degrees(yaw), 2),
            "pitch_deg": round(math.degrees(pitch), 2),
            "range_m": round(range_m, 3),
        }

    @property
    def answer(self) -> str:
        """Returns the solver's first utterance after the instruction, as the question judges read it
        ("" if it said nothing)."""
        if self._scene is None:
            return ""
        return solver_answer(self.task, self._scene) or ""

    def stage(self, success: bool) -> str:
        """Returns the episode's stage, one of `STAGES[task.name]`; `success` is the judge's verdict."""
        if success:
            return "success"
        task = self.task
        if isinstance(task, Question):
            text = None if self._scene is None else solver_answer(task, self._scene)
            if text is None:
                return "no_answer"
            return "wrong_kind" if parse_answer(task.instruction.kind, text) is None else "wrong_answer"
        if self._grabs:
            if self.grabbed:
                return "not_lifted" if isinstance(task, Lift) else "not_placed"
            if self.grabbed_wrong:
                return "grabbed_wrong"
            if self.aimed:
                return "not_grabbed"
            if self.approached:
                return "not_aimed"
        if self.saw or self.saw_referent is None:
            return "not_approached"
        return "never_saw"


def view_miss(camera_m, yaw_rad: float, pitch_rad: float, point_m) -> tuple[float, float, float, float]:
    """Returns how far a view misses a point: (angle between the view axis and the ray from the camera to
    the point, how far right of the view's heading it lies, how far above the view's pitch, the distance),
    in radians and metres: the signs of `sim.Playroom.view_bearings`."""
    dx, dy, dz = (p - c for p, c in zip(point_m, camera_m, strict=True))
    horizontal = math.hypot(dx, dy)
    distance = math.hypot(horizontal, dz)
    yaw = -((math.atan2(dy, dx) - yaw_rad + math.pi) % (2 * math.pi) - math.pi)  # headings grow leftward
    pitch = math.atan2(dz, horizontal) - pitch_rad
    axis = (
        math.cos(pitch_rad) * math.cos(yaw_rad),
        math.cos(pitch_rad) * math.sin(yaw_rad),
        math.sin(pitch_rad),
    )
    cos = (axis[0] * dx + axis[1] * dy + axis[2] * dz) / max(distance, 1e-9)
    return math.acos(max(-1.0, min(1.0, cos))), yaw, pitch, distance


def aim_summary(rows) -> dict | None:
    """Returns the aim of a task's episodes (`ProbeFunnel.aim` of each, with its "stage"): of those that came
    near an X, how many, and for the ones that never aimed ("not_aimed"), the medians of their closest aim
    and its parts and their share of near steps with an X in view. None where no episode came near."""
    near = [r for r in rows if r.get("aim")]
    if not near:
        return None
    out: dict = {"near": len(near)}
    missed = [r["aim"] for r in near if r.get("stage") == "not_aimed"]
    out["not_aimed"] = len(missed)
    if missed:
        out["not_aimed_median"] = {
            "closest_deg": _median(a["closest_deg"] for a in missed),
            "abs_yaw_deg": _median(abs(a["yaw_deg"]) for a in missed),
            "pitch_deg": _median(a["pitch_deg"] for a in missed),
            "range_m": _median(a["range_m"] for a in missed),
            "in_view_share": _median(a["in_view_steps"] / a["near_steps"] for a in missed),
        }
    return out


def _median(values) -> float:
    v = sorted(values)
    mid = len(v) // 2
    return round(v[mid] if len(v) % 2 else (v[mid - 1] + v[mid]) / 2, 3)


def funnel_counts(kind: str, stages) -> dict[str, int]:
    """Returns how many episodes of a probe kind stopped at each of its stages (zeros included)."""
    if kind not in STAGES:
        raise ValueError(f"probe kind {kind!r}; allowed: {tuple(STAGES)}")
    stages = list(stages)
    unknown = sorted(set(stages) - set(STAGES[kind]))
    if unknown:
        raise ValueError(f"stages {unknown} are not stages of {kind!r}; allowed: {STAGES[kind]}")
    return {s: stages.count(s) for s in STAGES[kind]}


_HEADINGS = {
    "never_saw": "never saw X",
    "not_approached": "saw, not near",
    "not_aimed": "near, not aimed",
    "not_grabbed": "aimed, no grab",
    "grabbed_wrong": "grabbed a non-X",
    "not_lifted": "held X, not high",
    "not_placed": "held X, not near Y",
    "no_answer": "no answer",
    "wrong_kind": "wrong kind of word",
    "wrong_answer": "wrong answer",
    "success": "success",
}


def funnel_table(tasks: dict) -> str:
    """Returns the funnels of a summary's tasks (`summarise(...)["tasks"]`) as Markdown: one table for the
    motor tasks and one for the questions, a row per task, "-" where a stage does not apply."""
    out = []
    groups = ((MOTOR_STAGES, ("go", "lift", "position")), (QUESTION_STAGES, ("colour", "existence", "count")))
    for stages, kinds in groups:
        rows = [k for k in kinds if "funnel" in tasks.get(k, {})]
        if not rows:
            continue
        questions = stages is QUESTION_STAGES
        head = ["task", "episodes", *(_HEADINGS[s] for s in stages)] + (["saw X"] if questions else [])
        lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
        for kind in rows:
            row = tasks[kind]
            cells = [kind, str(row["episodes"])]
            cells += [str(row["funnel"][s]) if s in row["funnel"] else "-" for s in stages]
            if questions:
                seen = row.get("saw_referent")
                cells.append("-" if seen is None else f"{seen['saw']}/{seen['episodes']}")
            lines.append("| " + " | ".join(cells) + " |")
        out.append("\n".join(lines))
    return "\n\n".join(out) + ("\n" if out else "")
