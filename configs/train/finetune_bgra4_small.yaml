# finetune_bgra_small.yaml with one change: each of the 2 online actors plays 4 rooms side by side, its agent
# steps (solvers and agent setters of all 4) batched in one forward (`actor_envs`; the paper's actor plays
# one room). `playroom bench train`: ~2x the actor's solver steps per second. Same 15 minutes, same data,
# same probes: the equal wall-clock table's BGR·A row with cheaper actors (README "Interactive training").
# Pinned to the settings this arm was measured with, before issue 29 made the paper's the defaults:
# a 30 Hz agent (action_repeat 1), one V-trace ratio for the whole action (vtrace_ratios joint), and the
# reward model's 8-slot buffer cut at each unroll start (history 8, carry_history false).
kind: gail
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011]
out: runs/finetune_bgra4_small
init_from: training/policies/default
variant: B.A
bc: true
rl: true
setter_replay: 0.5
dagger: false
preset: small
discriminator: small
discriminator_overrides: {history: 8, carry_history: false}
steps: 100000
time_budget_s: 900
batch_size: 4
unroll: 50
lr: 1.0e-4
reward_lr: 1.0e-4
gamma: 0.9
entropy_cost: 1.0e-5
episode_steps: 900
action_repeat: 1
vtrace_ratios: joint
online_actors: 2
actor_envs: 4
dataset_actors: 1
probe_every: 0
queue_size: 4
actor_cpus: 0.25
seed: 0
checkpoint_every: 50
keep_checkpoints: 2
log_every: 5
