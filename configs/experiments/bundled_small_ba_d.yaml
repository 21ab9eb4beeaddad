# One change at a time from the bundled solver (docs/experiments/solver-competence.md, "One change at a
# time"): the bundled weights fine-tuned by B·A on 1,000 fresh demonstrations of the six probe games from
# today's scripted expert (full-turn existence/count surveys, colour answers with the thing in view, 1 s of
# lingering after the verdict). No referent loss, no carried memory: this arm measures the new data alone.
# `make one-change-arms` trains it beside bundled_small_ba_dr.yaml, one thread each, then probes and pairs.
#   playroom generate --answers phrase --episodes 1000 --out runs/demos_d --seed 41 --prompts go lift "position object" \
#     "question about colour" "question about existence" count     (40 held out: --episodes 40 --seed 32)
# Ours, not the paper's: lr 3e-4 and batch 8 x 50 (as the bundled run), a 75-minute budget (three arms
# share the machine).
base: ../train/bundled_small_ba.yaml
data: [runs/demos_d]
validation_data: [runs/demos_rval]
eval_every: 400
out: runs/bundled_small_ba_d
init_from: training/policies/default
unroll_cache: true
steps: 20000
time_budget_s: 4500
keep_checkpoints: 4
