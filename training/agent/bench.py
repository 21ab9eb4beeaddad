"""Agent benchmark: BC training throughput, acting latency and parameter counts per preset.

`run(quick)` returns plain numbers for `playroom bench train`. Throughput is forward + backward of the full
B·A loss (BC, LM, OV) on random batches, in frames (B x T) per second; latency is one `Policy`-style step
(forward + sampling) at batch 1. Threads: `torch.set_num_threads(threads)` (default: every core).
"""

from __future__ import annotations

import os
import statistics
import time

import torch

from training.agent.configuration import PRESETS, AgentConfig, make_config
from training.agent.inputs import AgentActions, AgentInputs
from training.agent.losses import Batch, ObjectInView, compute_losses
from training.agent.modeling import Agent, parameter_count
from training.agent.trainer import native_bf16


def random_batch(config: AgentConfig, batch: int, length: int, generator: torch.Generator) -> Batch:
    """Returns a batch of random observations and actions with every target present somewhere."""
    g = generator
    b, t, n = batch, length, config.text_tokens

    def ids(*shape, p_pad=0.5):
        words = torch.randint(2, config.vocab_size, shape, generator=g)
        return torch.where(torch.rand(shape, generator=g) < p_pad, torch.zeros_like(words), words)

    look_op = torch.rand(b, t, generator=g) < 0.5
    key_op = torch.rand(b, t, generator=g) < 0.5
    lang_op = torch.rand(b, t, generator=g) < 0.2
    look = (torch.rand(b, t, 2, generator=g) * 2 - 1) * look_op.unsqueeze(-1)
    move = torch.randint(1, 9, (b, t), generator=g) * key_op
    inputs = AgentInputs(
        rgb=torch.randint(0, 256, (b, t, config.image_height, config.image_width, 3), generator=g).to(
            torch.uint8
        ),
        prompt=ids(b, t, n) * (torch.rand(b, 1, 1, generator=g) < 0.5),
        other=ids(b, t, n),
        prev_word=ids(b, t),
        step_features=torch.rand(b, t, config.step_features, generator=g) * 3,
        spoke=torch.rand(b, t, generator=g) < 0.5,
        first=torch.rand(b, t, generator=g) < 0.05,
    )
    actions = AgentActions(
        look_op=look_op,
        look=look,
        key_op=key_op,
        move=move,
        grab=(torch.rand(b, t, generator=g) < 0.1) & key_op,
        lang_op=lang_op,
        word=torch.randint(2, config.vocab_size, (b, t), generator=g) * lang_op,
    )
    ov = ObjectInView(
        pair=torch.randint(2, config.vocab_size, (b, t, 2), generator=g),
        label=torch.rand(b, t, generator=g) < 0.5,
        mask=torch.ones(b, t, dtype=torch.bool),
    )
    return Batch(inputs=inputs, actions=actions, valid=torch.ones(b, t, dtype=torch.bool), ov=ov)


def bc_frames_per_s(
    config: AgentConfig, batch: int, length: int, steps: int, seed: int = 0, bf16: bool = False
) -> float:
    """Returns frames per second of forward + backward of the config's loss, from the median step time
    (after one warm-up step; the median resists other work on a shared machine). `bf16`: the forward and
    losses under CPU autocast to bfloat16, as the trainer's `precision: bf16`."""
    torch.manual_seed(seed)
    agent = Agent(config)
    data = random_batch(config, batch, length, torch.Generator().manual_seed(seed))
    state = agent.initial_state(batch)

    def step() -> None:
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            total = compute_losses(agent, data, state).total
        total.backward()

    step()  # warm-up
    times = []
    for _ in range(steps):
        agent.zero_grad(set_to_none=True)
        start = time.perf_counter()
        step()
        times.append(time.perf_counter() - start)
    return batch * length / statistics.median(times)


@torch.inference_mode()  # as `Policy.act`
def inference_ms_per_step(config: AgentConfig, steps: int, seed: int = 0) -> float:
    """Returns milliseconds per acting step (forward + sampling every head) at batch 1."""
    torch.manual_seed(seed)
    agent = Agent(config).eval()
    data = random_batch(config, 1, 1, torch.Generator().manual_seed(seed))
    generator = torch.Generator().manual_seed(seed)
    state = agent.initial_state(1)
    for _ in range(3):  # warm-up
        output = agent(data.inputs, state)
        agent.policy(output, data.inputs, generator=generator)
    times = []
    for _ in range(steps):
        start = time.perf_counter()
        output = agent(data.inputs, state)
        agent.policy(output, data.inputs, generator=generator)
        times.append(time.perf_counter() - start)
        state = output.state
    return statistics.median(times) * 1000.0


def run(quick: bool = False, threads: int | None = None) -> dict:
    """Returns the benchmark's numbers; `quick` (about 20 s on 2 cores) times fewer steps.

    `bc_frames_per_s` is the BC loss alone (variant B); `ba_frames_per_s` adds LM (a second MMT pass over
    decoy texts) and OV (variant B·A). `paper` is timed on a small batch for a few steps only.
    `ba_bf16_frames_per_s` is B·A under bfloat16 autocast (the trainer's `precision: bf16`) for tiny and
    small, and `native_bf16` says whether this CPU multiplies bfloat16 natively (AMX: what `precision:
    auto` picks bf16 for); the ratio to `ba_frames_per_s` is measured in the same run.
    """
    threads = threads or os.cpu_count() or 1
    previous = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        plan = {  # preset: (batch, unroll, timed steps)
            "tiny": (16, 25, 3 if quick else 10),
            "small": (16, 25, 3 if quick else 8),
            "paper": (2, 10, 1 if quick else 3),
        }
        result: dict = {"threads": threads, "torch": torch.__version__, "batch_x_unroll": {}}
        for key in ("params", "bc_frames_per_s", "ba_frames_per_s"):
            result[key] = {}
        for name, (b, t, steps) in plan.items():
            result["params"][name] = parameter_count(Agent(PRESETS[name]))
            result["batch_x_unroll"][name] = [b, t]
            for key, variant in (("bc_frames_per_s", "B"), ("ba_frames_per_s", "B.A")):
                config = make_config(name, variant)
                result[key][name] = round(bc_frames_per_s(config, b, t, steps), 1)
        result["native_bf16"] = native_bf16(torch.device("cpu"))
        result["ba_bf16_frames_per_s"] = {
            name: round(
                bc_frames_per_s(make_config(name, "B.A"), *plan[name][:2], plan[name][2], bf16=True), 1
            )
            for name in ("tiny", "small")
        }
        result["bf16_speedup"] = {
            name: round(result["ba_bf16_frames_per_s"][name] / result["ba_frames_per_s"][name], 2)
            for name in ("tiny", "small")
        }
        result["inference_ms_per_step"] = {
            name: round(inference_ms_per_step(PRESETS[name], 10 if quick else 50), 2)
            for name in ("tiny", "small")
        }
        return result
    finally:
        torch.set_num_threads(previous)


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run(quick="--quick" in sys.argv), indent=2))
