"""Privileged referent targets: where the instruction's referent is in the solver's view (beyond the paper).

The paper's Object-in-View loss asks whether some colour-object pair is in view, whatever the instruction
says. The simulator knows more, exactly and for free: which entity the setter's words refer to and where
it is on the solver's screen. This module labels every recorded solver step with that, for an auxiliary
classifier on the agent's core (`training.agent.losses.referent_location`); at play time the agent still
sees only pixels and text, so it is a training signal only (issue 25, "Privileged training targets").

A step's label is an int: `NO_TARGET` (-1) before the instruction, when the words name nothing the room
has (or a landmark, which has no sight point), or for instructions without one referent (a row);
`NOT_IN_VIEW` (0) when no entity the referent can mean is in view; else 1 + the cell of the view grid
(`GRID`, rows top to bottom, raster order) holding the in-view match nearest the frame's centre. Objects
count as in view as the recorded `visible` says (centre or top unoccluded); furniture when its centre is
in the frame (no occlusion test). For instructions with a reference (put X near / on / under Y, touch X
with Y), the referent is X until the solver holds an X, then Y.

`object_cells` labels every recorded step with the view cell of each small object's centre (or -1 out of
the frame), for the Object-in-View map (`training.agent.losses.view_map`), which asks the step's
Object-in-View pair of every visual token, one per cell, instead of the core.

`referent_bearings` labels every step that has a referent with its direction from the view axis, in or out
of the frame, for a regression head on the core (`training.agent.losses.referent_bearing`).
"""

from __future__ import annotations

import numpy as np

from recordings.reader import EpisodeReader
from recordings.schema import fixed_column
from sim.room_scene import scene_of_room
from sim.room_spec import RoomSpec

GRID = (5, 6)
"""(rows, columns) of the view grid: the ResNet's output map of a 72x96 view in every preset."""
NO_TARGET = -1
"""Label of a step without a referent (masked out of the loss)."""
NOT_IN_VIEW = 0
"""Label of a step whose referent is nowhere in view."""
CLASSES = 1 + GRID[0] * GRID[1]
"""Classes of the referent classifier: not in view, then one per grid cell."""


def view_cell(x: float, y: float) -> int:
    """Returns the grid cell (0 .. rows*cols-1, raster order from the top left) of a frame point, x and y
    in [-1, 1] from left to right and bottom to top."""
    return int(view_cells(np.array([x]), np.array([y]))[0])


def view_cells(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Returns int64 cells of many frame points at once (`view_cell`'s rule)."""
    rows, cols = GRID
    col = np.clip(((np.asarray(x) + 1.0) / 2.0 * cols).astype(np.int64), 0, cols - 1)
    row = np.clip(((1.0 - np.asarray(y)) / 2.0 * rows).astype(np.int64), 0, rows - 1)
    return row * cols + col


def _keys(ref, scene) -> tuple[list[int], list[int]]:
    """Returns the object and furniture indices a reference can mean (landmarks have no sight point)."""
    from sim.relations import matches

    if ref is None or ref.category == "landmark":
        return [], []
    keys = matches(ref, scene)
    objects = [int(k.split(":")[1]) for k in keys if k.startswith("object:")]
    furniture = [int(k.split(":")[1]) for k in keys if k.startswith("furniture:")]
    return objects, furniture


def _referent_steps(episode: EpisodeReader, world):
    """Yields (step, object indices, furniture indices, visible object indices) for every recorded step that
    has a referent, with `world` (a `sim.Playroom`) posed at that step; the rules of `referent_labels`."""
    from sim.scripted import bindings

    spec = RoomSpec.from_json(episode.start.roomspec_json)
    table = episode.table(["qpos", "solver.visible", "solver.held", "setter.say"])
    n = table.num_rows
    says = table.column("setter.say").to_pylist()
    heard = [t for t, text in enumerate(says) if text]
    if not heard:
        return
    world.reset(spec)
    scene = scene_of_room(spec)
    visible = table.column("solver.visible").to_pylist()
    held = table.column("solver.held").to_numpy()
    qpos = fixed_column(table, "qpos", "<f8")  # (N, nq)
    goal = None  # (X objects, X furniture, Y objects, Y furniture)
    for t in range(heard[0], n):
        if says[t]:
            try:
                instruction = bindings.parse(says[t])
            except Exception:  # noqa: BLE001 - words from outside (a person, a policy) may not parse
                instruction = None
            if instruction is not None and not instruction.members:
                goal = (*_keys(instruction.target, scene), *_keys(instruction.reference, scene))
        if goal is None:
            continue
        x_objects, x_furniture, y_objects, y_furniture = goal
        objects, furniture = x_objects, x_furniture
        if (y_objects or y_furniture) and int(held[t]) in x_objects:
            objects, furniture = y_objects, y_furniture
        if not (objects or furniture):
            continue
        world.pose_kinematics(qpos[t])
        yield t, objects, furniture, visible[t]


def referent_labels(episode: EpisodeReader, world) -> np.ndarray:
    """Returns int64 (N,): the solver's referent label at each of the episode's N recorded steps.

    `world` is a `sim.Playroom` (no rendered roles needed) reset here to the episode's room and moved to
    each step's recorded positions (`pose_kinematics`).
    """
    labels = np.full(episode.num_steps, NO_TARGET, np.int64)
    for t, objects, furniture, visible in _referent_steps(episode, world):
        object_xy, furniture_xy = world.view_coordinates("solver")
        in_view = set(visible)
        points = [object_xy[i] for i in objects if i in in_view]
        points += [
            furniture_xy[i]
            for i in furniture
            if furniture_xy[i][2] > 0 and abs(furniture_xy[i][0]) <= 1 and abs(furniture_xy[i][1]) <= 1
        ]
        if not points:
            labels[t] = NOT_IN_VIEW
            continue
        x, y, _ = min(points, key=lambda p: p[0] * p[0] + p[1] * p[1])
        labels[t] = 1 + view_cell(float(x), float(y))
    return labels


def referent_bearings(episode: EpisodeReader, world) -> np.ndarray:
    """Returns float32 (N, 2): at each of the episode's N recorded steps, the (yaw, pitch) of the referent
    from the solver's view axis in radians (`sim.Playroom.view_bearings`: yaw + right, pitch + up), in view
    or not, occluded or not: the match nearest the axis where several can be meant. NaN where
    `referent_labels` has `NO_TARGET`. `world` as for `referent_labels`.

    Unlike the label's "not in view", this says where a referent that left the frame went: what a solver
    walking its last metre to an object below its view has to remember (issue 25, "approached, never
    aimed")."""
    bearings = np.full((episode.num_steps, 2), np.nan, np.float32)
    for t, objects, furniture, _ in _referent_steps(episode, world):
        object_yp, furniture_yp = world.view_bearings("solver")
        candidates = np.concatenate([object_yp[objects], furniture_yp[furniture]])  # (k, 2)
        cos_angle = np.cos(candidates[:, 0]) * np.cos(candidates[:, 1])  # the angle from the axis
        bearings[t] = candidates[int(np.argmax(cos_angle))]
    return bearings


def object_cells(episode: EpisodeReader, world) -> np.ndarray:
    """Returns int8 (N, objects): the view cell (`view_cell`) of each small object's centre in the solver's
    view at each of the episode's N recorded steps, -1 where the centre is outside the frame. Whether it is
    seen (not occluded) is the recorded `visible`'s to say; `world` as for `referent_labels`."""
    spec = RoomSpec.from_json(episode.start.roomspec_json)
    table = episode.table(["qpos"])
    qpos = fixed_column(table, "qpos", "<f8")  # (N, nq)
    cells = np.full((table.num_rows, len(spec.objects)), -1, np.int8)
    if not len(spec.objects):
        return cells
    world.reset(spec)
    for t in range(table.num_rows):
        world.pose_kinematics(qpos[t])
        xy, _ = world.view_coordinates("solver")
        inside = (xy[:, 2] > 0) & (np.abs(xy[:, 0]) <= 1) & (np.abs(xy[:, 1]) <= 1)
        cells[t] = np.where(inside, view_cells(xy[:, 0], xy[:, 1]), -1)
    return cells
