"""Hand-built rooms for simulator tests."""

from __future__ import annotations

import math

from sim.room_spec import AvatarSpec, FurnitureSpec, ObjectSpec, RoomSpec


def hand_room(objects=(), furniture=None, solver=((2.0, 3.0), 0.0), setter=((6.0, 1.0), math.pi)) -> RoomSpec:
    """Returns an 8 x 8 m L-shaped room with the given objects and two pieces of furniture by default."""
    if furniture is None:
        furniture = (
            FurnitureSpec("dining table", "blue", "medium", 0, (4.5, 0.5), math.pi / 2),
            FurnitureSpec("storage box", "green", "medium", 5, (0.35, 6.0), 0.0),
        )
    return RoomSpec(
        seed=None,
        size_m=(8.0, 8.0),
        notch_m=(2.0, 2.0),
        height_m=3.0,
        wall_colour="light blue",
        ceiling_colour="light yellow",
        features=(),
        furniture=tuple(furniture),
        objects=tuple(objects),
        avatars={"solver": AvatarSpec(*solver), "setter": AvatarSpec(*setter)},
    )


def one_object_room(
    type_: str, size: str = "medium", colour: str = "red", distance_m: float = 1.0
) -> RoomSpec:
    """Returns a room with one object on the floor `distance_m` in front of the solver."""
    obj = ObjectSpec(type_, colour, size, (2.0 + distance_m, 3.0, 0.001), 0.3, "floor")
    return hand_room(objects=(obj,))
