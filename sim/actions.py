"""What an avatar can do in one observation step, and the checks that keep bad actions out.

Paper, section "Action Representation": move keys (WASD and their combinations), a continuous mouse
look, a grab toggle, and words.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

MOVES = (
    "none",
    "forward",
    "back",
    "left",
    "right",
    "forward_left",
    "forward_right",
    "back_left",
    "back_right",
)
"""The 9 move values, by index."""
MOVE_DIRECTIONS = np.array(
    [[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]], dtype=np.float64
)
"""(forward, left) unit components of each move, before normalising diagonals."""
MOVE_DIRECTIONS[5:] /= math.sqrt(2.0)


@dataclass(frozen=True)
class AvatarAction:
    """One avatar's action for one observation step. Build through `AvatarAction.parse` to validate."""

    move: int = 0
    """Index into MOVES."""
    look: tuple[float, float] = (0.0, 0.0)
    """(dx, dy) in [-1, 1]: yaw rate (+ turns right) and pitch rate (+ looks up), as fractions of the max."""
    grab: bool = False
    """Toggle: take the object under the reticle, or drop the one held."""
    say: str = ""
    """Words spoken this step ("" for none)."""

    @classmethod
    def parse(cls, raw: AvatarAction | Mapping | None, who: str = "action") -> AvatarAction:
        """Returns a validated action from an `AvatarAction`, a mapping of its fields, or None (no-op)."""
        if raw is None:
            return NOOP
        if isinstance(raw, AvatarAction):
            fields = {"move": raw.move, "look": raw.look, "grab": raw.grab, "say": raw.say}
        elif isinstance(raw, Mapping):
            unknown = set(raw) - {"move", "look", "grab", "say"}
            if unknown:
                raise ValueError(f"{who}: unknown fields {sorted(unknown)}; allowed: move, look, grab, say")
            fields = dict(raw)
        else:
            raise ValueError(f"{who}: {type(raw).__name__}; need an AvatarAction or a mapping of its fields")
        move = fields.get("move", 0)
        if isinstance(move, np.ndarray) and move.shape == ():
            move = move.item()
        if (
            isinstance(move, bool)
            or not isinstance(move, int | np.integer)
            or not 0 <= int(move) < len(MOVES)
        ):
            raise ValueError(f"{who}.move: {move!r}; allowed: integers 0-8 ({', '.join(MOVES)})")
        look = fields.get("look", (0.0, 0.0))
        try:
            look_arr = np.asarray(look, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{who}.look: {look!r}; need two numbers in [-1, 1]") from None
        if look_arr.shape != (2,) or not np.all(np.isfinite(look_arr)) or np.any(np.abs(look_arr) > 1.0):
            raise ValueError(f"{who}.look: {look!r}; need shape (2,), finite, each in [-1, 1]")
        grab = fields.get("grab", False)
        if isinstance(grab, np.ndarray) and grab.shape == ():
            grab = grab.item()
        if not isinstance(grab, bool | int | np.integer | np.bool_) or int(grab) not in (0, 1):
            raise ValueError(f"{who}.grab: {grab!r}; allowed: True/False or 0/1")
        say = fields.get("say", "")
        if not isinstance(say, str):
            raise ValueError(f"{who}.say: {type(say).__name__}; need a string")
        return cls(int(move), (float(look_arr[0]), float(look_arr[1])), bool(grab), say)


NOOP = AvatarAction()
"""The action of an avatar that does nothing this step."""
