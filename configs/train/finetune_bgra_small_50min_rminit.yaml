# finetune_bgra_small_50min.yaml with the reward model's encoder (ResNet, word embedding, MMT) started from
# the bundled policy's (`reward_init_from`; the discriminator's MMT MLP widened to the agent's 256 so it
# copies) instead of untrained; only `out`, `reward_init_from` and `discriminator_overrides` differ (a test
# pins it). Why: in 50 minutes the untrained reward model took ~500 of its ~700 steps to start telling
# demonstrations from the agent (README "Interactive training"), so most of the RL ran on a reward near
# chance. Beyond the paper (its reward model trains from scratch, as does its agent); the copy is a start,
# not a share: the two models train apart. Measured: it separated no sooner, and the arm is not
# measurably ahead of B·A (README).
#   playroom train configs/train/finetune_bgra_small_50min_rminit.yaml
# then: playroom eval probes --solver RUN/agent/checkpoints/last-step --episodes 20 --seed 1 --json
# Pinned to the settings this arm was measured with, before issue 29 made the paper's the defaults:
# a 30 Hz agent (action_repeat 1), one V-trace ratio for the whole action (vtrace_ratios joint), and the
# reward model's 8-slot buffer cut at each unroll start (history 8, carry_history false).
kind: gail
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011]
out: runs/finetune_bgra_small_50min_rminit
init_from: training/policies/default
reward_init_from: training/policies/default
variant: B.A
bc: true
rl: true
value_at_chance: true
setter_replay: 0.5
dagger: false
preset: small
discriminator: small
discriminator_overrides: {mmt_mlp: 256, history: 8, carry_history: false}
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
