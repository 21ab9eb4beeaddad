# The paper's B(no lang.) agent (language inputs zeroed) trained exactly as the bundled B·A policy
# (configs/train/bundled_small_ba.yaml): the same 800 demonstrations (runs/demos seed 11, runs/demos2 seed
# 12), batch 8x50, lr 3e-4, seed 0, 7,500 steps; only the variant differs (training/agent/configuration.py
# VARIANTS). README "The agent"; make ablation-table.
data: [runs/demos/session-0000, runs/demos/session-0001, runs/demos/session-0002, runs/demos/session-0003, runs/demos/session-0004, runs/demos/session-0005, runs/demos/session-0006, runs/demos/session-0007, runs/demos/session-0008, runs/demos/session-0009, runs/demos/session-0010, runs/demos/session-0011, runs/demos2/session-0000, runs/demos2/session-0001, runs/demos2/session-0002, runs/demos2/session-0003, runs/demos2/session-0004, runs/demos2/session-0005, runs/demos2/session-0006, runs/demos2/session-0007, runs/demos2/session-0008, runs/demos2/session-0009, runs/demos2/session-0010, runs/demos2/session-0011, runs/demos2/session-0012, runs/demos2/session-0013, runs/demos2/session-0014, runs/demos2/session-0015, runs/demos2/session-0016, runs/demos2/session-0017, runs/demos2/session-0018, runs/demos2/session-0019]
out: runs/bundled_small_b_nolang
preset: small
variant: B-no-lang
role: solver
steps: 7500
batch_size: 8
unroll: 50
lr: 3.0e-4
beta1: 0.0
beta2: 0.999
seed: 0
checkpoint_every: 250
keep_checkpoints: 8
keep_every: 1000
log_every: 25
