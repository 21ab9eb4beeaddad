"""Fixtures for simulator tests."""

from __future__ import annotations

import pytest
from sim_rooms import one_object_room

from sim.room_spec import RoomSpec


@pytest.fixture
def room_with_duck() -> RoomSpec:
    """Returns a room with a rubber duck 1 m in front of the solver."""
    return one_object_room("rubber duck")
