# DAgger against BC at equal CPU time (issue 25; `make dagger-vs-bc`): B·A + DAgger started from the
# one-word recipe's 7,500-step checkpoint (`make word-scratch`) on the same 1,000 demonstrations
# (runs/demos_w), against the same checkpoint's BC run going on for as long: `make dagger-vs-bc` passes
# `--time-budget` = the seconds `make word-long` trained from step 7,500 to step 12,000
# (tools/train_seconds.py) and pairs the two; the 3,600 s below is for a run by hand.
# B = 4 demonstration + 4 expert-labelled online unrolls a step (8 in all, as the BC run's batch), both online
# actors replaying demonstrations' setters, no RL; the expert answers in one word, as runs/demos_w does.
#   playroom train configs/experiments/dagger_from_w.yaml        (or `make dagger-vs-bc`)
# Ours, not the paper's (its agents learn from human data, which cannot label the agent's own states):
# fine-tuning, not from scratch, and the BC run's learning rate (3e-4; dagger_small has 1e-4).
# At 30 Hz (action_repeat 1), as the checkpoint it starts from was trained and is probed.
base: ../train/dagger_small.yaml
data: [runs/demos_w]
out: runs/dagger_from_w
init_from: runs/scratch_small_ba_w/checkpoints/step_00007500
steps: 100000
time_budget_s: 3600
lr: 3.0e-4
action_repeat: 1
dagger_answers: word
probe_every: 0
checkpoint_every: 50
keep_checkpoints: 2
log_every: 5
precision: auto
