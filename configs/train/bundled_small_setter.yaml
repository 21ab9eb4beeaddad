# The bundled setter (`training/policies/default_setter/`): the bundled solver's weights (`small` B·A, BC on
# 800 demonstrations) fine-tuned by behavioural cloning on the scripted setter's trajectories of 600 fresh
# demonstrations of the probe-task games (the agent is setter when its prompt is non-empty: paper
# "Supervised Learning"), so one network has seen both roles' data and the setter starts from a trained
# ResNet, MMT and Object-in-View head:
#   playroom generate --answers phrase --episodes 300 --out runs/demos3 --workers 2 --seed 14 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom generate --answers phrase --episodes 300 --out runs/demos4 --workers 2 --seed 15 --prompts (the same)
#   playroom generate --answers phrase --episodes 25 --out runs/demos_val --workers 2 --seed 16 --prompts (the same)
#   OMP_NUM_THREADS=2 playroom train configs/train/bundled_small_setter.yaml    (or `make bundled-setter`)
# Deviations (CPU): a separate setter checkpoint (the paper trains one agent on both roles' data at once);
# lr 3e-4 as the bundled solver's (batches of 8 unrolls instead of 192); 90 minutes of training.
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011, runs/demos4/session-0000, runs/demos4/session-0001, runs/demos4/session-0002, runs/demos4/session-0003, runs/demos4/session-0004, runs/demos4/session-0005, runs/demos4/session-0006, runs/demos4/session-0007, runs/demos4/session-0008, runs/demos4/session-0009, runs/demos4/session-0010, runs/demos4/session-0011]
validation_data: [runs/demos_val/session-0000]
out: runs/bundled_small_setter
init_from: training/policies/default
preset: small
variant: B.A
role: setter
steps: 100000
time_budget_s: 5400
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
keep_checkpoints: 3
keep_every: 1000
log_every: 25
eval_every: 1000
eval_setter_episodes: 16
