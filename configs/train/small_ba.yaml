# BC training of the `small` agent with the auxiliary losses (the paper's B·A), on scripted demonstrations.
# Record data first: playroom generate --out runs/demos --episodes N; then
#   python -m training.agent.trainer configs/train/small_ba.yaml     (resume: --resume runs/small_ba)
data: [runs/demos/session-0000]
out: runs/small_ba
preset: small
variant: B.A
role: solver
steps: 20000
batch_size: 16
unroll: 50
lr: 1.0e-4
beta1: 0.0
beta2: 0.999
seed: 0
checkpoint_every: 500
keep_checkpoints: 3
log_every: 20
