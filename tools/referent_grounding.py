"""Can the agent's vision tell which of the objects in view is the one the instruction names? A supervised
readout test.

    python tools/referent_grounding.py DATA [--episodes 400] [--stride 3] [--steps 3000] [--seed 0]
        [--readout regress|score] [--arms words no-words bundled bundled-no-words] [--json]

`tools/aim_resolution.py` found that the `small` ResNet places an object alone in view to under a degree,
so where the probes' lift and position episodes never bring the X under the reticle, it is not for want of
resolution. What it left open is the other half of finding the X: telling it from the other toys in view,
which takes the words. From the recorded solver frames of DATA (a `playroom generate` directory) where the
instruction's X and at least one other small object are in view (and only one object in view matches the
instruction), a readout given the frame and the instruction picks one of the objects in view. Reported on
held-out frames: how often the pick is the X, overall and by the X's depth (near: under 1.5 m, the probes'
"approached"; mid: 1.5-3 m; far: beyond), beside chance (one over the objects in view) and the pick of a
solver that takes the object nearest the reticle; and again on the frames where another object is nearer
the reticle than the X (the demonstrator mostly looks toward the X, so the object in the middle of the view
is often the X without any words).

Readouts (each trained with Adam, batch 64, `--steps` steps; the words are a bag of 32-unit embeddings, the
mean over the instruction's words):

- `regress`: a 256-unit MLP on the ResNet's flattened output map, the map's channels scaled and shifted by
  the words (FiLM: a gain and a bias per channel), regresses the X's direction from the view axis (yaw,
  pitch, degrees, from the simulator's privileged state) on an L1 loss; its pick is the object in view whose
  direction is nearest the prediction. The readout has to find the objects as well as choose among them.
- `score`: each object in view is scored by a 256-unit MLP from the output map's features where it lies
  (bilinear, at its centre: the 5x6 map is what the agent's core attends over), its place in the frame and
  the words, with a softmax over the objects in view (cross-entropy); its pick is the best scored. The
  objects are given, so this asks only whether the features there say which of them the words name.

Arms:

- `words`: the `small` preset's ResNet trained with the readout: what this architecture can learn of which
  object the words mean, from these frames;
- `no-words`: the same with the words left out: the floor a solver deaf to the words reaches (it can still
  learn which object a demonstrator tends to look at);
- `bundled`, `bundled-no-words`: the bundled policy's ResNet, frozen, with and without the words: whether
  behavioural cloning kept in its features what tells the toys apart.

Frames are split by episode (every fifth episode held out).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from aim_resolution import fit, instructed_views, trunk

MAX_OBJECTS = 8
"""Objects in view kept per frame (the nearest the reticle first); a frame with more keeps these."""
DEPTHS = (("near", 0.0, 1.5), ("mid", 1.5, 3.0), ("far", 3.0, float("inf")))
"""The X's depth buckets in metres; "near" is the probes' "approached" (within 1.5 m)."""


def collect(data: list[Path], episodes: int, stride: int) -> dict[str, np.ndarray]:
    """Returns the frames (N, H, W, 3) uint8 with the instruction's word ids (N, 16), the directions of the
    objects in view (N, MAX_OBJECTS, 2) degrees (yaw + right, pitch + up; NaN past the frame's objects) and
    their places in the frame (`spots`, the same shape: x, y in [-1, 1], right and up), which of them is the
    X (N,), the X's depth (N,) and the episode number (N,) of every `stride`-th step after the
    instruction of the first `episodes` episodes of each DATA where the X and another small object are in
    the solver's recorded view and no other object in view matches the instruction."""
    from sim import language

    frames, words, candidates, spots, which, depths, owners = [], [], [], [], [], [], []
    for view in instructed_views(data, episodes):
        ids = language.encode(view.text, language.MAX_TOKENS).astype(np.int64)
        kept = []
        for t in range(view.heard, len(view.visible), stride):
            seen = [int(i) for i in view.visible[t]]
            if len(seen) < 2 or sum(i in view.targets for i in seen) != 1:
                continue
            where = view.coordinates(t)
            inside = [i for i in seen if where[i, 2] > 0 and abs(where[i, 0]) <= 1 and abs(where[i, 1]) <= 1]
            if len(inside) < 2 or not any(i in view.targets for i in inside):
                continue
            inside.sort(key=lambda i: np.hypot(where[i, 0], where[i, 1]))
            inside = inside[:MAX_OBJECTS]
            if not any(i in view.targets for i in inside):
                continue
            row = np.full((MAX_OBJECTS, 2), np.nan, np.float32)
            spot = np.full((MAX_OBJECTS, 2), np.nan, np.float32)
            for k, i in enumerate(inside):
                row[k] = view.degrees(where[i, 0], where[i, 1])
                spot[k] = where[i, :2]
            x = next(k for k, i in enumerate(inside) if i in view.targets)
            kept.append(t)
            candidates.append(row)
            spots.append(spot)
            which.append(x)
            depths.append(float(where[inside[x], 2]))
        if kept:
            frames.append(view.episode.frames("solver")[kept])
            words += [ids] * len(kept)
            owners += [view.number] * len(kept)
    if not frames:
        raise SystemExit(f"{data}: no step of the first {episodes} episodes has the X in view beside another")
    return {
        "frames": np.concatenate(frames),
        "words": np.stack(words),
        "candidates": np.stack(candidates),
        "spots": np.stack(spots),
        "which": np.asarray(which),
        "depth": np.asarray(depths, np.float32),
        "owner": np.asarray(owners),
    }


def picks(predicted: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """Returns, for each frame, the index of the object in view whose direction is nearest `predicted`
    (N, 2) among `candidates` (N, K, 2), NaN rows being no object."""
    distance = np.hypot(*(candidates - predicted[:, None, :]).transpose(2, 0, 1))
    return np.nanargmin(np.where(np.isnan(distance), np.inf, distance), axis=1)


def scores(chosen: np.ndarray, data: dict[str, np.ndarray], rows: np.ndarray) -> dict:
    """Returns how often `chosen` (one pick per row of `rows`) is the X: overall, by the X's depth, and on
    the frames where another object is nearer the reticle than the X (where looking ahead is no help)."""
    right = chosen == data["which"][rows]
    depth = data["depth"][rows]
    out = {"frames": len(rows), "accuracy": round(float(right.mean()), 3) if len(rows) else None}
    for name, low, high in DEPTHS:
        inside = (depth >= low) & (depth < high)
        out[name] = {"frames": int(inside.sum())}
        if inside.any():
            out[name]["accuracy"] = round(float(right[inside].mean()), 3)
    aside = data["which"][rows] != 0
    out["x_not_nearest_reticle"] = {"frames": int(aside.sum())}
    if aside.any():
        out["x_not_nearest_reticle"]["accuracy"] = round(float(right[aside].mean()), 3)
    return out


def baselines(data: dict[str, np.ndarray], rows: np.ndarray) -> dict:
    """Returns chance (the mean of one over the objects in view) and the nearest-the-reticle pick."""
    objects = (~np.isnan(data["candidates"][rows, :, 0])).sum(axis=1)
    return {
        "chance": round(float(np.mean(1.0 / objects)), 3),
        "objects_in_view_mean": round(float(objects.mean()), 2),
        "nearest_reticle": scores(np.zeros(len(rows), np.int64), data, rows),  # candidates sort by it
    }


ARMS = ("words", "no-words", "bundled", "bundled-no-words")
READOUTS = ("regress", "score")


def run_arm(
    arm: str, data: dict[str, np.ndarray], held: np.ndarray, steps: int, seed: int, readout: str = "regress"
) -> dict:
    """Trains an arm's readout (and trunk, where it trains) and returns its held-out picks' scores."""
    import torch
    from torch import nn

    from sim import language

    torch.manual_seed(seed)
    blocks, trains = trunk("bundled" if arm.startswith("bundled") else "scratch")
    blocks.requires_grad_(trains)
    blocks.train(trains)
    hears = not arm.endswith("no-words")
    frames = data["frames"]
    with torch.no_grad():
        shape = blocks(torch.zeros(1, 3, *frames.shape[1:3])).shape
    channels = shape[1]
    embed = nn.EmbeddingBag(len(language.VOCAB), 32, mode="mean", padding_idx=language.PAD_ID)
    modules = [embed]
    which = torch.from_numpy(data["which"])
    present = torch.from_numpy(~np.isnan(data["spots"][:, :, 0]))
    # grid_sample's grid: x left to right, y top to bottom, both in [-1, 1]
    grid = torch.from_numpy(np.nan_to_num(data["spots"] * np.array([1.0, -1.0], np.float32)))
    if readout == "regress":
        film = nn.Linear(32, 2 * channels)
        nn.init.zeros_(film.weight)
        nn.init.zeros_(film.bias)
        head = nn.Sequential(nn.Linear(int(np.prod(shape[1:])), 256), nn.ReLU(), nn.Linear(256, 2))
        modules += [film, head]
        target = torch.from_numpy(np.nan_to_num(data["candidates"][np.arange(len(frames)), data["which"]]))
    else:
        head = nn.Sequential(nn.Linear(channels + 2 + 32, 256), nn.ReLU(), nn.Linear(256, 1))
        modules += [head]

    def words(rows: np.ndarray) -> torch.Tensor:
        w = embed(torch.from_numpy(data["words"][rows]))
        return w if hears else torch.zeros_like(w)

    def forward(rows: np.ndarray) -> torch.Tensor:
        x = torch.from_numpy(frames[rows]).permute(0, 3, 1, 2).float() * (1.0 / 255.0)
        fmap = blocks(x)
        if readout == "regress":
            if hears:
                gain, bias = film(words(rows)).chunk(2, dim=1)
                fmap = torch.relu(fmap * (1 + gain[:, :, None, None]) + bias[:, :, None, None])
            return head(fmap.flatten(1))
        # Each object in view scored from the map's features where it lies, its place, and the words.
        spots = grid[rows]
        local = nn.functional.grid_sample(fmap, spots[:, :, None, :], align_corners=False)[..., 0]
        w = words(rows)[:, None, :].expand(-1, spots.shape[1], -1)
        logits = head(torch.cat([local.transpose(1, 2), spots, w], dim=2))[..., 0]
        return logits.masked_fill(~present[rows], float("-inf"))

    def loss_of(rows: np.ndarray) -> torch.Tensor:
        out = forward(rows)
        if readout == "regress":
            return (out - target[rows]).abs().mean()
        return nn.functional.cross_entropy(out, which[rows])

    params = [q for m in modules for q in m.parameters()] + (list(blocks.parameters()) if trains else [])
    train = fit(loss_of, params, held, steps, seed)
    blocks.eval()
    test = np.flatnonzero(held)
    with torch.no_grad():
        out = torch.cat([forward(test[i : i + 256]) for i in range(0, len(test), 256)]).numpy()
    chosen = picks(out, data["candidates"][test]) if readout == "regress" else out.argmax(axis=1)
    return {**scores(chosen, data, test), "train_frames": len(train)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("data", type=Path, nargs="+")
    parser.add_argument("--episodes", type=int, default=400)
    parser.add_argument("--stride", type=int, default=3)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--arms", nargs="+", default=list(ARMS[:3]), choices=ARMS)
    parser.add_argument("--readout", default="regress", choices=READOUTS)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    data = collect(args.data, args.episodes, args.stride)
    held = data["owner"] % 5 == 0
    test = np.flatnonzero(held)
    out = {
        "data": [str(d) for d in args.data],
        "episodes": args.episodes,
        "stride": args.stride,
        "steps": args.steps,
        "seed": args.seed,
        "readout": args.readout,
        "frames": len(data["frames"]),
        "held_out_frames": len(test),
        **baselines(data, test),
        "arms": {},
    }
    for arm in args.arms:
        out["arms"][arm] = run_arm(arm, data, held, args.steps, args.seed, args.readout)
        if not args.json:
            print(arm, out["arms"][arm], file=sys.stderr)
    print(json.dumps(out, indent=None if args.json else 2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
