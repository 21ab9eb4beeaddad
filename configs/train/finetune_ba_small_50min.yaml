# The same arm as finetune_ba_small.yaml with 50 minutes of training instead of 15 (only `out` and
# `time_budget_s` differ; a test pins that): does BGR·A pull ahead of B·A when each has more time? README
# "Interactive training", `make finetune-long`.
# Equal wall-clock fine-tuning from the bundled policy (issue: GAIL/RL vs BC on CPU). Each run starts
# from training/policies/default (`small` B·A, BC on 800 demonstrations) and trains for 50 minutes
# (`time_budget_s`) on 300 fresh scripted demonstrations the bundled policy never saw:
#   playroom generate --episodes 300 --out runs/demos3 --workers 2 --seed 14 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom train configs/train/finetune_ba_small_50min.yaml
# then: playroom eval probes --solver RUN/.../checkpoints/last-step --episodes 20 --seed 1 --json
# Deviations (CPU): fine-tuning instead of training from scratch (the paper trains every agent from
# scratch for ~1e9 frames); lr 1e-4 for every arm (paper's); BC batch 8 = the GAIL learner's 2 x B.
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011]
out: runs/finetune_ba_small_50min
init_from: training/policies/default
preset: small
variant: B.A
role: solver
steps: 100000
time_budget_s: 3000
batch_size: 8
unroll: 50
lr: 1.0e-4
beta1: 0.0
beta2: 0.999
seed: 0
checkpoint_every: 250
keep_checkpoints: 2
log_every: 25
