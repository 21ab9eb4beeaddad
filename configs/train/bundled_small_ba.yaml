# The run that produced the bundled policy candidate: `small` B·A on 300 scripted demonstrations of the
# probe-task games (go, lift, position object, colour/existence/count questions).
#   playroom generate --episodes 300 --out runs/demos --workers 2 --seed 11 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom train configs/train/bundled_small_ba.yaml
data: [runs/demos/session-0000, runs/demos/session-0001, runs/demos/session-0002, runs/demos/session-0003,
       runs/demos/session-0004, runs/demos/session-0005, runs/demos/session-0006, runs/demos/session-0007,
       runs/demos/session-0008, runs/demos/session-0009, runs/demos/session-0010, runs/demos/session-0011]
out: runs/bundled_small_ba
preset: small
variant: B.A
role: solver
steps: 1400
batch_size: 8
unroll: 50
lr: 1.0e-4
beta1: 0.0
beta2: 0.999
seed: 0
checkpoint_every: 200
keep_checkpoints: 3
log_every: 20
