# Equal wall-clock fine-tuning from the bundled policy (issue: GAIL/RL vs BC on CPU). Each run starts
# from training/policies/default (`small` B·A, BC on 800 demonstrations) and trains for 15 minutes
# (`time_budget_s`) on 300 fresh scripted demonstrations the bundled policy never saw:
#   playroom generate --episodes 300 --out runs/demos3 --workers 2 --seed 14 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom train configs/train/finetune_bgra_small.yaml
# then: playroom eval probes --solver RUN/.../checkpoints/last-step --episodes 20 --seed 1 --json
# Deviations (CPU): fine-tuning instead of training from scratch (the paper trains every agent from
# scratch for ~1e9 frames); lr 1e-4 for every arm (paper's); BGR·A: B = 4 BC + 4 RL unrolls, 2 online actors (one replays a
# demonstration's setter), 30 s episodes; the reward model starts untrained.
# Pinned to the settings this arm was measured with, before issue 29 made the paper's the defaults:
# a 30 Hz agent (action_repeat 1), one V-trace ratio for the whole action (vtrace_ratios joint), and the
# reward model's 8-slot buffer cut at each unroll start (history 8, carry_history false).
kind: gail
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011]
out: runs/finetune_bgra_small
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
dataset_actors: 1
probe_every: 0
queue_size: 4
actor_cpus: 0.25
seed: 0
checkpoint_every: 50
keep_checkpoints: 2
log_every: 5
