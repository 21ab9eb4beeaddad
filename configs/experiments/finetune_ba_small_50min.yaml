# finetune_ba_small.yaml with 50 minutes of training instead of 15: does BGR·A pull ahead of B·A when each
# has more time? docs/experiments/interactive-50min.md, `make finetune-long`.
base: finetune_ba_small.yaml
out: runs/finetune_ba_small_50min
time_budget_s: 3000
