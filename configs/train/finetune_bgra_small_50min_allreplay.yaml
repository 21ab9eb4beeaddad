# finetune_bgra_small_50min.yaml with setter replay in every online episode (both actors) instead of half;
# only `out` and `setter_replay` differ (a test pins it). Why: the agent's own setter is the bundled solver
# policy, which as setter says ~1 word in half its episodes (README "The bundled setter"), so at this scale the
# interactive half of the RL episodes carry no usable instruction, and the reward model can tell them from
# demonstrations by the setter's words alone, whatever the solver does (D on the agent alternated between
# ~0.31 and ~0.62 batch to batch in the 50-minute BGR·A). With every setter replayed, the only difference left
# between positives and negatives is the solver's behaviour, and every RL unroll follows a real instruction,
# as the probes do. A deviation from the paper (its setter replay is half the episodes; its agent's setter
# was trained on both roles). Measured: the reward model stayed at chance (D 0.50 / 0.49-0.50 throughout), and
# the arm is not measurably ahead of B·A (+0.03 over 240 paired probe episodes, p 0.44; README).
#   playroom train configs/train/finetune_bgra_small_50min_allreplay.yaml
# then: playroom eval probes --solver RUN/agent/checkpoints/last-step --episodes 20 --seed 1 --json
# Pinned to the settings this arm was measured with, before issue 29 made the paper's the defaults:
# a 30 Hz agent (action_repeat 1), one V-trace ratio for the whole action (vtrace_ratios joint), and the
# reward model's 8-slot buffer cut at each unroll start (history 8, carry_history false).
kind: gail
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011]
out: runs/finetune_bgra_small_50min_allreplay
init_from: training/policies/default
variant: B.A
bc: true
rl: true
value_at_chance: true
setter_replay: 1.0
dagger: false
preset: small
discriminator: small
discriminator_overrides: {history: 8, carry_history: false}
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
