"""Can the agent's vision tell where an object is finely enough to aim at it? A supervised readout test.

    python tools/aim_resolution.py DATA [--episodes 400] [--stride 3] [--steps 3000] [--seed 0]
        [--arms scratch bundled stride1] [--json]

Every lift and position funnel of issue 25 stops most often at "approached, never aimed": the X within
1.5 m, never the grasp target, whose rays are 2.5 degrees apart (`SimConfig.grasp_cone_deg`). This asks
whether the `small` preset's ResNet can place an object that precisely at all, apart from what the
instruction means: from the recorded solver frames of DATA (a `playroom generate` directory) where exactly
one small object is in view and it is the instruction's X (so no words are needed to say which), it
regresses the object centre's angles from the view axis (yaw, pitch, in degrees, from the simulator's
privileged state) and reports the held-out error near the reticle, where the aim is decided.

Arms (each the same readout, a 256-unit MLP on the ResNet's flattened output map, trained with Adam on an L1
loss, batch 64, `--steps` steps):

- `scratch`: the `small` preset's ResNet (stride-2 stem, blocks 16-32-32, each pooled), trained with it:
  what that architecture can learn when the target asks for position;
- `bundled`: the bundled policy's own ResNet, frozen: what behavioural cloning put in its features;
- `stride1`: `scratch` with a stride-1 stem (the paper's first block), 4x the first block's work.

Frames are split by episode (every fifth episode held out). Errors are in degrees: the median |error| of
each angle and the share of frames whose error vector is within 2.5 degrees, over the held-out frames by how
far their object is from the reticle (`buckets`: within 2.5 degrees, 2.5 to 10, beyond 10), beside the same
for predicting the reticle itself ("predict_zero").
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

NEAR_DEG = 10.0
"""Held-out frames whose object lies within this many degrees of the reticle are the ones aiming needs."""
CONE_DEG = 2.5
"""The grasp rays' spacing (`SimConfig.grasp_cone_deg`)."""


def collect(data: list[Path], episodes: int, stride: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns frames uint8 (N, H, W, 3), angles float32 (N, 2) (yaw + right, pitch + up, degrees) and the
    episode number (N,) of every `stride`-th step after the instruction of the first `episodes` episodes of
    each DATA with an object X (the instruction's target) as the only small object in the solver's recorded
    view."""
    frames, angles, owners = [], [], []
    for view in instructed_views(data, episodes):
        steps = [
            t
            for t in range(view.heard, len(view.visible), stride)
            if len(view.visible[t]) == 1 and view.visible[t][0] in view.targets
        ]
        kept = []
        for t in steps:
            x, y, depth = view.coordinates(t)[view.visible[t][0]]
            if depth <= 0 or abs(x) > 1 or abs(y) > 1:
                continue
            kept.append(t)
            angles.append(view.degrees(x, y))
        if kept:
            frames.append(view.episode.frames("solver")[kept])
            owners += [view.number] * len(kept)
    if not frames:
        raise SystemExit(f"{data}: no step of the first {episodes} episodes has an X alone in view")
    return np.concatenate(frames), np.asarray(angles, np.float32), np.asarray(owners)


@dataclass
class InstructedView:
    """One recorded episode whose setter named an object X, ready to be posed step by step: its number among
    the episodes read, the reader, the instruction's text and step, the room's object indices that match
    X, and the small objects in the solver's recorded view at each step."""

    number: int
    episode: object
    text: str
    heard: int
    targets: frozenset[int]
    visible: list
    world: object
    qpos: np.ndarray

    def coordinates(self, t: int) -> np.ndarray:
        """Returns where each small object lies in the solver's view at step t, (n, 3) of (x, y, depth)
        (`Playroom.view_coordinates`)."""
        self.world.pose_kinematics(self.qpos[t])
        return self.world.view_coordinates("solver")[0]

    def degrees(self, x: float, y: float) -> tuple[float, float]:
        """Returns a view position (x, y in [-1, 1]) as (yaw + right, pitch + up) degrees off the axis."""
        tan_half = self.world._tan_half_fov_xy  # noqa: SLF001 - the view's own field of view
        return math.degrees(math.atan(x * tan_half[0])), math.degrees(math.atan(y * tan_half[1]))


def instructed_views(data: list[Path], episodes: int):
    """Yields an `InstructedView` of each of the first `episodes` episodes of each DATA whose setter's first
    utterance parses to an instruction about a small object (lift, position, a question about one), the
    simulator reset to its recorded room (one world, reused: consume each view before the next)."""
    from recordings.reader import SessionReader
    from recordings.schema import fixed_column
    from sim import Playroom, SimConfig
    from sim.relations import matches
    from sim.room_scene import scene_of_room
    from sim.room_spec import RoomSpec
    from sim.scripted import bindings

    world = Playroom(SimConfig(rendered_roles=()))
    every = (e for d in data for e in itertools.islice(_episodes(d, SessionReader), episodes))
    for seen, episode in enumerate(every):
        table = episode.table(["qpos", "solver.visible", "setter.say"])
        says = table.column("setter.say").to_pylist()
        heard = next((t for t, text in enumerate(says) if text), None)
        if heard is None:
            continue
        try:
            instruction = bindings.parse(says[heard])
        except Exception:  # noqa: BLE001 - a recorded utterance may not parse
            continue
        if instruction is None or instruction.target is None or instruction.target.category != "object":
            continue
        spec = RoomSpec.from_json(episode.start.roomspec_json)
        targets = frozenset(int(k.split(":")[1]) for k in matches(instruction.target, scene_of_room(spec)))
        world.reset(spec)
        yield InstructedView(
            number=seen,
            episode=episode,
            text=says[heard],
            heard=heard,
            targets=targets,
            visible=table.column("solver.visible").to_pylist(),
            world=world,
            qpos=fixed_column(table, "qpos", "<f8"),
        )


def _episodes(directory: Path, reader):
    """Yields a `playroom generate` directory's episodes in order."""
    for session in sorted(p for p in Path(directory).iterdir() if p.name.startswith("session-")):
        yield from reader(session)


def trunk(arm: str):
    """Returns (the ResNet's blocks, whether they train) for an arm."""
    import dataclasses

    from training.agent.configuration import SMALL
    from training.agent.modeling import ResNet

    if arm == "bundled":
        from training.agent.policy import load_agent
        from training.policies import policy_dir

        agent, _ = load_agent(policy_dir("default"))
        return agent.resnet.blocks, False
    config = SMALL if arm == "scratch" else dataclasses.replace(SMALL, stem_stride=1)
    return ResNet(config).blocks, True


def run_arm(arm: str, frames, angles, held, steps: int, seed: int) -> dict:
    """Trains an arm's readout (and trunk, where it trains) and returns its held-out errors."""
    import torch
    from torch import nn

    torch.manual_seed(seed)
    blocks, trains = trunk(arm)
    blocks.requires_grad_(trains)
    blocks.train(trains)

    def features(rgb: np.ndarray) -> torch.Tensor:
        x = torch.from_numpy(rgb).permute(0, 3, 1, 2).float() * (1.0 / 255.0)
        return blocks(x).flatten(1)

    with torch.no_grad():
        width = features(frames[:1]).shape[1]
    head = nn.Sequential(nn.Linear(width, 256), nn.ReLU(), nn.Linear(256, 2))
    params = list(head.parameters()) + (list(blocks.parameters()) if trains else [])
    target = torch.from_numpy(angles)
    train = fit(
        lambda rows: (head(features(frames[rows])) - target[rows]).abs().mean(), params, held, steps, seed
    )
    blocks.eval()
    test = np.flatnonzero(held)
    with torch.no_grad():
        chunks = [head(features(frames[test[i : i + 256]])) for i in range(0, len(test), 256)]
        predicted = torch.cat(chunks).numpy()
    return {**buckets(predicted - angles[test], angles[test]), "train_frames": len(train)}


def fit(loss_of, params, held: np.ndarray, steps: int, seed: int) -> np.ndarray:
    """Minimises `loss_of(rows)` over `steps` batches of 64 rows drawn (with `seed`) from those not `held`,
    with Adam at 1e-3 on `params`; returns the training rows."""
    import torch

    optimiser = torch.optim.Adam(params, lr=1e-3)
    rng = np.random.default_rng(seed)
    train = np.flatnonzero(~held)
    for _ in range(steps):
        loss = loss_of(rng.choice(train, 64))
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    return train


def buckets(error: np.ndarray, truth: np.ndarray) -> dict:
    """Returns the errors of held-out frames by how far their object is from the reticle: "centred" (within
    `CONE_DEG`), "off" (`CONE_DEG` to `NEAR_DEG`: the aim is not there yet, and a look must say which way)
    and "far" (beyond `NEAR_DEG`)."""
    off = np.hypot(*truth.T)
    return {
        "centred": _errors(error[off < CONE_DEG]),
        "off": _errors(error[(off >= CONE_DEG) & (off <= NEAR_DEG)]),
        "far": _errors(error[off > NEAR_DEG]),
    }


def _errors(error: np.ndarray) -> dict:
    if not len(error):
        return {"frames": 0}
    return {
        "frames": len(error),
        "median_abs_yaw_deg": round(float(np.median(np.abs(error[:, 0]))), 2),
        "median_abs_pitch_deg": round(float(np.median(np.abs(error[:, 1]))), 2),
        "within_cone": round(float(np.mean(np.hypot(*error.T) <= CONE_DEG)), 3),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("data", type=Path, nargs="+")
    parser.add_argument("--episodes", type=int, default=400)
    parser.add_argument("--stride", type=int, default=3)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--arms", nargs="+", default=["scratch", "bundled"], choices=["scratch", "bundled", "stride1"]
    )
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    frames, angles, owners = collect(args.data, args.episodes, args.stride)
    held = owners % 5 == 0
    out = {
        "data": [str(d) for d in args.data],
        "episodes": args.episodes,
        "stride": args.stride,
        "steps": args.steps,
        "seed": args.seed,
        "frames": len(frames),
        "held_out_frames": int(held.sum()),
        "predict_zero": buckets(-angles[held], angles[held]),
        "arms": {},
    }
    for arm in args.arms:
        out["arms"][arm] = run_arm(arm, frames, angles, held, args.steps, args.seed)
        if not args.json:
            print(arm, out["arms"][arm], file=sys.stderr)
    print(json.dumps(out, indent=None if args.json else 2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
