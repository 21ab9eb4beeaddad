# A second BC stage on the bundled solver (docs/experiments/solver-competence.md): step 7,500 of
# `bundled_small_ba.yaml` fine-tuned by B·A on 2,000 fresh scripted demonstrations of the six probe games,
# with two additions beyond the paper: the privileged referent loss (`agent.referent_weight`: which cell of
# the view holds what the instruction names; training only) and memory carried across unrolls
# (`carry_memory`). Measured: it answers a question once instead of repeating it, but goes to named things
# less often than its parent (pooled -0.07 over two probe seeds), so it is not bundled. `make stage2r-policy`.
#   playroom generate --answers phrase --episodes 2000 --out runs/demos_r --seed 31 --prompts go lift "position object" \
#     "question about colour" "question about existence" count     (40 held out: --episodes 40 --seed 32)
# Ours, not the paper's: lr 3e-4 (as the first stage), batch 8 x 50, a 60-minute budget on 2 cores,
# referent_weight 3 (about the motor term's size when it starts).
base: ../train/bundled_small_ba.yaml
data: [runs/demos_r]
validation_data: [runs/demos_rval]
eval_every: 1000
out: runs/bundled_small_ba_r
init_from: runs/bundled_small_ba_v2/checkpoints/step_00007500
agent: {referent_weight: 3.0}
carry_memory: true
unroll_cache: true
steps: 20000
time_budget_s: 3600
keep_checkpoints: 4
