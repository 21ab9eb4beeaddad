# BG: behavioural cloning + GAIL, no auxiliary losses on the agent or the discriminator (paper table
# "Agent Nomenclature").
# Record demonstrations first: playroom generate --episodes 100 --out runs/demos --workers 2
# then: playroom train configs/train/bg_small.yaml   (resume: playroom train --resume RUN; a cluster: --ray-address)
# Deviations for 2 CPU cores: B = 4 (paper 192, appendix "Reinforcement Learning"), 30 s interactive
# episodes (paper 120 s), 2 online actors (paper 2,000 x 4 environments, appendix "Actors").
# The paper's settings (issue 29): the agent acts at 15 Hz, each action held 2 steps, on demonstrations
# strided by skipping every other step (appendix "GAIL Data Processing"); V-trace ratios per policy head
# (appendix "Reinforcement Learning"); the reward model's buffer e_{t-16} ... e_t reaches back across
# unroll starts (the `small` preset's defaults, appendix "Buffered Memory").
kind: gail
out: runs/bg_small
variant: B
discriminator_overrides: {lm_weight: 0.0, augment: false}
bc: true
rl: true
setter_replay: 0.0
dagger: false
data: [runs/demos/session-0000, runs/demos/session-0001, runs/demos/session-0002, runs/demos/session-0003]
preset: small
discriminator: small
steps: 2000
batch_size: 4
unroll: 50
lr: 1.0e-4
reward_lr: 1.0e-4
gamma: 0.9
entropy_cost: 1.0e-5
episode_steps: 900
action_repeat: 2
stride_mode: skip
vtrace_ratios: per_head
online_actors: 2
dataset_actors: 1
probe_every: 500
probe_episodes: 2
queue_size: 4
actor_cpus: 0.25
seed: 0
checkpoint_every: 100
keep_checkpoints: 3
log_every: 10
