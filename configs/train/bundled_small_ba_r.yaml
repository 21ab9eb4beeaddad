# The bundled solver's second stage (issue 25): the first bundled policy (`bundled_small_ba.yaml`, step
# 7,500) fine-tuned by B·A on 2,000 fresh scripted demonstrations of the six probe games, with two
# additions beyond the paper: the privileged referent loss (`agent.referent_weight`: which cell of the view
# holds what the instruction names; training only) and memory carried across unrolls (`carry_memory`).
#   playroom generate --episodes 2000 --out runs/demos_r --workers 2 --seed 31 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom generate --episodes 40 --out runs/demos_rval --workers 2 --seed 32 --prompts (the same)
#   OMP_NUM_THREADS=2 playroom train configs/train/bundled_small_ba_r.yaml     (or `make bundled-policy`)
# Deviations (ours, not the paper's): lr 3e-4 (as the first stage), batch 8 x 50, and a 60-minute budget
# on this 2-core machine; referent_weight 3 (about the motor term's size when it starts).
data: [runs/demos_r]
validation_data: [runs/demos_rval]
eval_every: 1000
out: runs/bundled_small_ba_r
init_from: runs/bundled_small_ba_v2/checkpoints/step_00007500
preset: small
variant: B.A
agent: {referent_weight: 3.0}
carry_memory: true
unroll_cache: true
role: solver
steps: 20000
time_budget_s: 3600
batch_size: 8
unroll: 50
lr: 3.0e-4
beta1: 0.0
beta2: 0.999
seed: 0
checkpoint_every: 250
keep_checkpoints: 4
keep_every: 1000
log_every: 25
