"""The hierarchical look code: a continuous (dx, dy) as a sequence of 3x3 cell choices.

Paper, section "Action Representation": "the first sampled action splits the window bounded by (-1, 1) x
(-1, 1) into 9 squares. The second action splits the selected square into 9 further squares, and so on."
With L levels each axis is cut into 3**L cells; level l's choice is the l-th base-3 digit of the cell
index of each axis, packed as `row * 3 + column` (column from dx, row from dy, 0 = the negative side).
Decoding returns the cell centre, so the error is at most half a cell: 1 / 3**L per axis (0.0041 for the
paper's 5 levels, within its 0.01 resolution). The centre cell at every level decodes to exactly 0.
"""

from __future__ import annotations

import torch

SPLIT = 3
"""Cells per axis per level."""
CHOICES = SPLIT * SPLIT
"""Choices per level (9)."""


def max_error(levels: int) -> float:
    """Returns the largest |decode(encode(x)) - x| per axis for `levels` levels."""
    return 1.0 / SPLIT**levels


def encode(look: torch.Tensor, levels: int = 5) -> torch.Tensor:
    """Returns the level choices of looks: float (..., 2) in [-1, 1] -> int64 (..., levels) in 0..8."""
    cells = SPLIT**levels
    unit = (look.to(torch.float64).clamp(-1.0, 1.0) + 1.0) * 0.5  # (..., 2) in [0, 1]
    index = torch.clamp(torch.floor(unit * cells), 0, cells - 1).to(torch.int64)  # (..., 2)
    choices = []
    for level in range(levels):
        digit = (index // SPLIT ** (levels - 1 - level)) % SPLIT  # (..., 2): (column, row)
        choices.append(digit[..., 1] * SPLIT + digit[..., 0])
    return torch.stack(choices, dim=-1)  # (..., levels)


def decode(choices: torch.Tensor) -> torch.Tensor:
    """Returns the cell centres of level choices: int (..., levels) in 0..8 -> float32 (..., 2)."""
    levels = choices.shape[-1]
    if choices.numel() and (int(choices.min()) < 0 or int(choices.max()) >= CHOICES):
        raise ValueError(f"look choices: need values in 0..{CHOICES - 1}")
    weights = SPLIT ** torch.arange(levels - 1, -1, -1, device=choices.device)  # (levels,)
    column = ((choices % SPLIT) * weights).sum(-1)  # (...,)
    row = ((choices // SPLIT) * weights).sum(-1)
    index = torch.stack([column, row], dim=-1).to(torch.float64)  # (..., 2)
    return ((index + 0.5) / SPLIT**levels * 2.0 - 1.0).to(torch.float32)
