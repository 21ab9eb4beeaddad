"""Interactive-training throughput for `playroom bench train`: actor environment steps and learner samples.

`run(quick)` times, in this process and on the `small` agent and reward model:

- `actor_env_steps_per_s`: an interactive actor (`OnlineActor`: the agent as setter and solver in a
  rendered room, one forward pass each per step, the reward model once per unroll) in solver steps per second,
  on one torch thread as the Ray actors run (batch-1 steps on two threads contending with other processes
  ran 50x slower here); `actor_env_steps_per_s_batched` the same for an actor playing `envs` rooms side by
  side (`ActorConfig.envs`, its agent steps batched), measured in the same run; both at the default
  `ActorConfig.action_repeat` (2: each solver step is two observation steps of the world);
- `learner_samples_per_s`: the agent learner step on a BC batch plus an RL batch (2 x B unrolls of T),
  forward and backward, in frames per second; and `reward_learner_samples_per_s` likewise for the reward
  model's demonstration plus agent batch.

The learners are timed on `learner_threads` threads (default 1, as they run under Ray with
OMP_NUM_THREADS=1 on this 2-core machine; two threads competing with other processes ran 30x slower here).
Medians over timed repeats after a warm-up; the BC half of the learner batch is random (its cost does not
depend on the data), the RL half is real actor unrolls.
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import torch

from training.agent.bench import random_batch
from training.agent.configuration import make_config
from training.agent.modeling import Agent
from training.rl.discriminator import Discriminator
from training.rl.discriminator_config import DISCRIMINATOR_PRESETS
from training.rl.interactive import (
    ActorConfig,
    DemoBatch,
    LearnerConfig,
    OnlineActor,
    agent_learner_step,
    reward_learner_step,
    stack_unrolls,
)


def run(quick: bool = False, preset: str = "small", learner_threads: int = 1, envs: int = 4) -> dict:
    """Returns the interactive-training numbers (see the module docstring); the caller's thread count is
    restored afterwards."""
    caller_threads = torch.get_num_threads()
    try:
        return _run(quick, preset, learner_threads, envs)
    finally:
        torch.set_num_threads(caller_threads)


def _run(quick: bool, preset: str, learner_threads: int, envs: int) -> dict:
    torch.manual_seed(0)
    T, B = (10, 2) if quick else (50, 4)
    repeats = 2 if quick else 3
    config = make_config(preset, "B.A")
    agent, model = Agent(config), Discriminator(DISCRIMINATOR_PRESETS[preset])
    torch.set_num_threads(1)  # as in the Ray actors (OMP_NUM_THREADS=1)
    actor = OnlineActor(ActorConfig(unroll=T, episode_steps=10 * T), agent, model)
    actor.unroll()  # warm-up: GL context, first room, allocator
    unrolls, times = [], []
    for _ in range(max(repeats, B)):
        start = time.perf_counter()
        unrolls.append(actor.unroll())
        times.append(time.perf_counter() - start)
    actor.close()
    batched = _batched_actor_steps_per_s(agent, model, T, repeats, envs)
    torch.set_num_threads(learner_threads)
    online = stack_unrolls(unrolls[:B])
    bc = random_batch(config, B, T, torch.Generator().manual_seed(0))
    agent.train()
    optimizer = torch.optim.Adam(agent.parameters(), lr=1e-4, betas=(0.0, 0.999))
    learner = _median_time(lambda: agent_learner_step(agent, optimizer, LearnerConfig(), bc, online), repeats)
    model.train()
    rm_optimizer = torch.optim.Adam(model.parameters(), lr=1e-4, betas=(0.9, 0.999))
    generator = torch.Generator().manual_seed(0)
    demo = DemoBatch(bc, online.context)  # the demonstrations' context costs what the agent's does
    rm = _median_time(lambda: reward_learner_step(model, rm_optimizer, demo, online, generator), repeats)
    bf16 = LearnerConfig(bf16=True)
    learner_bf16 = _median_time(lambda: agent_learner_step(agent, optimizer, bf16, bc, online), repeats)
    rm_bf16 = _median_time(
        lambda: reward_learner_step(model, rm_optimizer, demo, online, generator, bf16=True), repeats
    )
    return {
        "interactive_preset": preset,
        "actor_env_steps_per_s": T / statistics.median(times),
        "actor_env_steps_per_s_batched": batched,
        "interactive_actor_envs_batched": envs,
        "learner_samples_per_s": 2 * B * T / learner,
        "reward_learner_samples_per_s": 2 * B * T / rm,
        "learner_samples_per_s_bf16": 2 * B * T / learner_bf16,
        "reward_learner_samples_per_s_bf16": 2 * B * T / rm_bf16,
        "interactive_unroll": T,
        "interactive_batch": f"2x{B}",
        "interactive_actor_threads": 1,
        "interactive_learner_threads": learner_threads,
    }


def _batched_actor_steps_per_s(agent, model, T: int, repeats: int, envs: int) -> float:
    """Solver steps per second of an actor playing `envs` rooms side by side (one round: T steps in each)."""
    actor = OnlineActor(ActorConfig(unroll=T, episode_steps=10 * T, envs=envs), agent, model)
    for _ in range(envs):
        actor.unroll()  # warm-up round
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(envs):
            actor.unroll()
        times.append(time.perf_counter() - start)
    actor.close()
    return envs * T / statistics.median(times)


def _median_time(step, repeats: int) -> float:
    step()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        step()
        times.append(time.perf_counter() - start)
    return float(np.median(times))
