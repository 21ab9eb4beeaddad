# The equal wall-clock table's B·A arm (docs/experiments/interactive-15min.md, `make finetune-table`):
# the bundled policy (training/policies/default) fine-tuned by BC for 15 minutes (`time_budget_s`) on 300
# fresh scripted demonstrations it never saw, with the paper's lr 1e-4 as every arm of the table:
#   playroom generate --answers phrase --episodes 300 --out runs/demos3 --workers 2 --seed 14 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom train configs/experiments/finetune_ba_small.yaml
# then: playroom eval probes --solver RUN/checkpoints/last-step --episodes 20 --seed 1 --json
# Deviation (CPU): fine-tuning instead of training from scratch (the paper trains every agent from scratch,
# with 2,000 online actors, appendix "Actors"); the bundled run's BC batch 8 = the GAIL learner's 2 x B.
base: ../train/bundled_small_ba.yaml
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011]
out: runs/finetune_ba_small
init_from: training/policies/default
steps: 100000
time_budget_s: 900
lr: 1.0e-4
keep_checkpoints: 2
keep_every: 0
