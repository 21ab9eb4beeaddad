# The equal wall-clock table's B·A + DAgger arm (docs/experiments/interactive-15min.md,
# `make finetune-table`): ../train/dagger_small.yaml started from the bundled policy
# (training/policies/default) and trained for 15 minutes (`time_budget_s`) on 300 fresh scripted
# demonstrations it never saw. B = 4 demonstration + 4 expert-labelled online unrolls, both online actors
# replaying demonstrations' setters, no RL.
#   playroom generate --answers phrase --episodes 300 --out runs/demos3 --workers 2 --seed 14 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom train configs/experiments/finetune_dagger_small.yaml
# then: playroom eval probes --solver RUN/agent/checkpoints/last-step --episodes 20 --seed 1 --json
# Deviation (CPU): fine-tuning instead of training from scratch (the paper trains every agent from scratch,
# with 2,000 online actors, appendix "Actors"); no probe actor during training.
# Pinned to the settings this arm was measured with, before issue 29 made the paper's the defaults:
# a 30 Hz agent (action_repeat 1), one V-trace ratio for the whole action (vtrace_ratios joint), and the
# reward model's 8-slot buffer cut at each unroll start (history 8, carry_history false); and before the
# expert's answers became one word, its phrase answers (dagger_answers phrase).
base: ../train/dagger_small.yaml
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011]
out: runs/finetune_dagger_small
init_from: training/policies/default
steps: 100000
time_budget_s: 900
action_repeat: 1
vtrace_ratios: joint
dagger_answers: phrase
discriminator_overrides: {history: 8, carry_history: false}
probe_every: 0
checkpoint_every: 50
keep_checkpoints: 2
log_every: 5
# Pinned: measured in float32, before `precision` existed.
precision: fp32
