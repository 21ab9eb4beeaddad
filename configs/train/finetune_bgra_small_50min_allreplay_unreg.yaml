# finetune_bgra_small_50min_allreplay.yaml with the reward model unregularised (no RandAugment, no Language
# Matching: BG's discriminator) and every setter still replayed; only `out` and `discriminator_overrides`
# differ (a test pins it). Why: with every setter replayed the regularised reward model stayed at chance for
# all its ~700 steps, while BG's unregularised one separated at once (README "Interactive training") - but
# BG's agent batches held the agent's own setter. With the setter the same on both sides, does the
# unregularised reward model tell the agent's solver from the expert's, and does that reward help? The
# agent keeps its auxiliary losses (the ·A); the paper regularises its discriminator, so this is a deviation.
# Measured: D stayed at 0.50 / 0.50 for all 792 steps (BG's separation was the agent's own setter), and the
# arm is -0.02 of B·A over 240 paired probe episodes (p 0.62; README).
#   playroom train configs/train/finetune_bgra_small_50min_allreplay_unreg.yaml
# then: playroom eval probes --solver RUN/agent/checkpoints/last-step --episodes 20 --seed 1 --json
# Pinned to the settings this arm was measured with, before issue 29 made the paper's the defaults:
# a 30 Hz agent (action_repeat 1), one V-trace ratio for the whole action (vtrace_ratios joint), and the
# reward model's 8-slot buffer cut at each unroll start (history 8, carry_history false).
kind: gail
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011]
out: runs/finetune_bgra_small_50min_allreplay_unreg
init_from: training/policies/default
variant: B.A
bc: true
rl: true
value_at_chance: true
setter_replay: 1.0
dagger: false
preset: small
discriminator: small
discriminator_overrides: {lm_weight: 0.0, augment: false, history: 8, carry_history: false}
steps: 100000
time_budget_s: 3000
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
