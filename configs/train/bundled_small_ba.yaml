# The run that produced the bundled policy: `small` B·A on 800 scripted demonstrations of the probe-task
# games (go, lift, position object, colour/existence/count questions), ~200k solver steps.
#   playroom generate --answers phrase --episodes 300 --out runs/demos --workers 2 --seed 11 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom generate --answers phrase --episodes 500 --out runs/demos2 --workers 2 --seed 12 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   OMP_NUM_THREADS=2 playroom train configs/train/bundled_small_ba.yaml        (or `make bundled-policy`)
# The bundled checkpoint is step 7,500 of this run (3.0M frames, ~4 h on this 2-core machine: steps 1-5,000
# on one thread beside other jobs, 5,000-7,500 on two), resumed twice with `playroom train --resume`.
# Deviation: lr 3e-4 instead of the paper's 1e-4 (appendix "Agent Training"): with batches of 8 unrolls
# instead of 192 and a ~2M-frame CPU budget, the first run at 1e-4 (1400 steps) had barely moved its look loss.
data: [runs/demos/session-0000, runs/demos/session-0001, runs/demos/session-0002, runs/demos/session-0003, runs/demos/session-0004, runs/demos/session-0005, runs/demos/session-0006, runs/demos/session-0007, runs/demos/session-0008, runs/demos/session-0009, runs/demos/session-0010, runs/demos/session-0011, runs/demos2/session-0000, runs/demos2/session-0001, runs/demos2/session-0002, runs/demos2/session-0003, runs/demos2/session-0004, runs/demos2/session-0005, runs/demos2/session-0006, runs/demos2/session-0007, runs/demos2/session-0008, runs/demos2/session-0009, runs/demos2/session-0010, runs/demos2/session-0011, runs/demos2/session-0012, runs/demos2/session-0013, runs/demos2/session-0014, runs/demos2/session-0015, runs/demos2/session-0016, runs/demos2/session-0017, runs/demos2/session-0018, runs/demos2/session-0019]
out: runs/bundled_small_ba_v2
preset: small
variant: B.A
role: solver
steps: 7500
batch_size: 8
unroll: 50
lr: 3.0e-4
beta1: 0.0
beta2: 0.999
seed: 0
# Pinned: the bundled checkpoint trained in float32; `precision: auto` (bf16 autocast on an AMX CPU or a
# bf16 GPU) trains `small` B·A ~1.6x faster (`playroom bench train --json`, bf16_speedup).
precision: fp32
checkpoint_every: 250
keep_checkpoints: 8
keep_every: 1000
log_every: 25
