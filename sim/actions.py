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
    """One avatar's action for one observation step; invalid values raise ValueError on construction."""

    move: int = 0
    """Index into MOVES."""
    look: tuple[float, float] = (0.0, 0.0)
    """(dx, dy) in [-1, 1]: yaw rate (+ turns right) and pitch rate (+ looks up), as fractions of the max."""
    grab: bool = False
    """Toggle: take the object under the reticle, or drop the one held."""
    say: str = ""
    """Words spoken this step ("" for none)."""

    def __post_init__(self) -> None:
        move, look, grab, say = _checked(self.move, self.look, self.grab, self.say, "AvatarAction")
        object.__setattr__(self, "move", move)
        object.__setattr__(self, "look", look)
        object.__setattr__(self, "grab", grab)
        object.__setattr__(self, "say", say)

    @classmethod
    def parse(cls, raw: AvatarAction | Mapping | None, who: str = "action") -> AvatarAction:
        """Returns a validated action from an `AvatarAction`, a mapping of its fields, or None (no-op)."""
        if raw is None:
            return NOOP
        if isinstance(raw, AvatarAction):
            return raw
        if not isinstance(raw, Mapping):
            raise ValueError(f"{who}: {type(raw).__name__}; need an AvatarAction or a mapping of its fields")
        unknown = set(raw) - {"move", "look", "grab", "say"}
        if unknown:
            raise ValueError(f"{who}: unknown fields {sorted(unknown)}; allowed: move, look, grab, say")
        values = _checked(
            raw.get("move", 0), raw.get("look", (0.0, 0.0)), raw.get("grab", False), raw.get("say", ""), who
        )
        return cls(*values)


def _checked(move, look, grab, say, who: str) -> tuple[int, tuple[float, float], bool, str]:
    """Returns the fields as plain Python values, or raises ValueError naming the bad one."""
    if type(move) is not int:  # the common case skips NumPy entirely
        if isinstance(move, np.ndarray) and move.shape == ():
            move = move.item()
        if isinstance(move, bool | np.bool_) or not isinstance(move, int | np.integer):
            raise ValueError(f"{who}.move: {move!r}; allowed: integers 0-8 ({', '.join(MOVES)})")
        move = int(move)
    if not 0 <= move < len(MOVES):
        raise ValueError(f"{who}.move: {move!r}; allowed: integers 0-8 ({', '.join(MOVES)})")
    if type(look) is tuple and len(look) == 2 and type(look[0]) is float and type(look[1]) is float:
        x, y = look
    else:
        try:
            arr = np.asarray(look, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{who}.look: {look!r}; need two numbers in [-1, 1]") from None
        if arr.shape != (2,):
            raise ValueError(f"{who}.look: shape {arr.shape}; need shape (2,), each in [-1, 1]")
        x, y = float(arr[0]), float(arr[1])
    if not (-1.0 <= x <= 1.0 and -1.0 <= y <= 1.0):  # NaN fails every comparison
        raise ValueError(f"{who}.look: {look!r}; need two finite numbers, each in [-1, 1]")
    if type(grab) is not bool:
        if isinstance(grab, np.ndarray) and grab.shape == ():
            grab = grab.item()
        if not isinstance(grab, bool | int | np.integer | np.bool_) or int(grab) not in (0, 1):
            raise ValueError(f"{who}.grab: {grab!r}; allowed: True/False or 0/1")
        grab = bool(grab)
    if not isinstance(say, str):
        raise ValueError(f"{who}.say: {type(say).__name__}; need a string")
    return move, (x, y), grab, say


NOOP = AvatarAction()
"""The action of an avatar that does nothing this step."""
