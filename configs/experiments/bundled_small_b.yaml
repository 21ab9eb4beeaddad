# The paper's B agent (no auxiliary losses) trained exactly as the bundled B·A policy: the same 800
# demonstrations, batch 8x50, lr 3e-4, seed 0, 7,500 steps; only the variant differs
# (training/agent/configuration.py VARIANTS). docs/experiments/bc-ablations.md; `make ablation-table`.
base: ../train/bundled_small_ba.yaml
out: runs/bundled_small_b
variant: B
