"""The simulator and the recordings schema agree on names they both spell out (neither imports the other)."""

from __future__ import annotations

from recordings import protocol
from sim import actions, room_spec


def test_move_names_agree():
    assert protocol.MOVES == actions.MOVES


def test_role_names_agree():
    assert protocol.ROLES == room_spec.ROLES
