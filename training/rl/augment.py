"""RandAugment-style geometric augmentation of the discriminator's images, seeded.

Paper, appendix "GAIL Data Processing": "two random geometric image augmentations were performed from the
set of rotation, shearing, and translation. In addition, the images were randomly cropped by 10 pixels"
(RandAugment, Cubuk et al. 2020). Per image we pick two distinct operations of the three, each with a
magnitude drawn uniformly up to its limit and a random sign, then crop a window 10 pixels smaller in each
dimension at a random offset and scale it back to the full size, so the ResNet sees the usual 96x72. All of
it is one affine map per image (`F.affine_grid` / `F.grid_sample`, bilinear, zeros outside), so a batch is
augmented in two calls. The magnitude limits are ours (the paper gives none): moderate, so that objects
stay recognisable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F

OPERATIONS = ("rotate", "shear", "translate")
"""The geometric operations two of which are applied to every image."""


@dataclass(frozen=True)
class AugmentConfig:
    """How strongly images are perturbed."""

    operations: int = 2
    """Operations applied per image, drawn without replacement from `OPERATIONS` (paper: two)."""
    crop_pixels: int = 10
    """The random crop is this many pixels smaller in height and width (paper: 10)."""
    max_rotate_deg: float = 15.0
    """Largest rotation, either way."""
    max_shear: float = 0.2
    """Largest horizontal shear factor, either way."""
    max_translate: float = 0.1
    """Largest translation as a fraction of the image size, on each axis, either way."""

    def __post_init__(self) -> None:
        if not 0 <= self.operations <= len(OPERATIONS):
            raise ValueError(f"AugmentConfig.operations: {self.operations}; allowed 0-{len(OPERATIONS)}")
        if self.crop_pixels < 0:
            raise ValueError(f"AugmentConfig.crop_pixels: {self.crop_pixels}; need >= 0")
        for name in ("max_rotate_deg", "max_shear", "max_translate"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"AugmentConfig.{name}: {getattr(self, name)!r}; need a number >= 0")


def _uniform(n: int, limit: float, generator: torch.Generator) -> torch.Tensor:
    return (torch.rand(n, generator=generator, dtype=torch.float64) * 2 - 1) * limit


def affine_matrices(
    n: int, height: int, width: int, config: AugmentConfig, generator: torch.Generator
) -> torch.Tensor:
    """Returns float64 (n, 2, 3): per image, the map from output to input coordinates in [-1, 1]."""
    eye = torch.eye(3, dtype=torch.float64).expand(n, 3, 3)
    chosen = torch.rand(n, len(OPERATIONS), generator=generator).argsort(-1)[:, : config.operations]
    use = torch.zeros(n, len(OPERATIONS), dtype=torch.bool).scatter_(1, chosen, True)  # (n, 3)
    angle = _uniform(n, math.radians(config.max_rotate_deg), generator) * use[:, 0]
    shear = _uniform(n, config.max_shear, generator) * use[:, 1]
    shift = torch.stack([_uniform(n, 2 * config.max_translate, generator) for _ in range(2)], -1)
    shift = shift * use[:, 2:3]  # (n, 2): in normalised units, where the image spans 2
    rotate = eye.clone()
    rotate[:, 0, 0], rotate[:, 0, 1] = angle.cos(), -angle.sin() * height / width
    rotate[:, 1, 0], rotate[:, 1, 1] = angle.sin() * width / height, angle.cos()  # square pixels
    shear_m = eye.clone()
    shear_m[:, 0, 1] = shear
    translate = eye.clone()
    translate[:, :2, 2] = shift
    # The crop: a window (H - c) x (W - c) at a random offset, stretched to the full image.
    sy, sx = (height - config.crop_pixels) / height, (width - config.crop_pixels) / width
    crop = eye.clone()
    crop[:, 0, 0], crop[:, 1, 1] = sx, sy
    crop[:, 0, 2] = _uniform(n, 1 - sx, generator)
    crop[:, 1, 2] = _uniform(n, 1 - sy, generator)
    return (crop @ translate @ shear_m @ rotate)[:, :2]


def augment(rgb: torch.Tensor, config: AugmentConfig, generator: torch.Generator) -> torch.Tensor:
    """Returns augmented images: uint8 (..., H, W, 3) in, uint8 of the same shape out."""
    lead, (height, width) = rgb.shape[:-3], rgb.shape[-3:-1]
    flat = rgb.reshape(-1, height, width, 3)
    theta = affine_matrices(len(flat), height, width, config, generator).to(torch.float32)
    x = flat.permute(0, 3, 1, 2).float()  # (N, 3, H, W)
    grid = F.affine_grid(theta, list(x.shape), align_corners=False)
    y = F.grid_sample(x, grid, mode="bilinear", padding_mode="zeros", align_corners=False)
    out = y.round().clamp(0, 255).to(torch.uint8).permute(0, 2, 3, 1)
    return out.reshape(*lead, height, width, 3)
