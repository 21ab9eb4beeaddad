# finetune_bgra_small.yaml with 50 minutes of training instead of 15 and the value head started at the
# return of a reward model at chance (`value_at_chance`: the bundled policy's value head never trained, so
# its 0 made every early advantage ~ +6.9). Paired with finetune_ba_small_50min: does BGR·A pull ahead of
# B·A given more time? docs/experiments/interactive-50min.md, `make finetune-long`.
base: finetune_bgra_small.yaml
out: runs/finetune_bgra_small_50min
time_budget_s: 3000
value_at_chance: true
