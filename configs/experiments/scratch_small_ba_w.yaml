# The bundled recipe from scratch on one-word-answer demonstrations, the first candidate for the next
# bundled solver (docs/experiments/solver-competence.md, "Answer words"). runs/demos_w is the scaling
# curve's 1,000-demonstration set (seed 41, runs/demos_d) regenerated with `--answers word`: the same
# episodes, only the answer words differ. So its step-3,000 checkpoint (a `keep_every` milestone) pairs
# with the scaling curve's 1,000-demonstration point (`runs/scaling/n001000`, phrase answers, the same
# recipe, the same 3,000 bf16 steps), and its last, 7,500 steps (the bundled policy's 3.0M frames), is the
# candidate. bf16 where native (`precision: auto`; the bundled recipe pins fp32, as its weights trained).
#   playroom generate --episodes 1000 --out runs/demos_w --seed 41 --answers word --prompts go lift \
#     "position object" "question about colour" "question about existence" count
#   playroom train configs/experiments/scratch_small_ba_w.yaml          (or `make word-scratch`)
base: ../train/bundled_small_ba.yaml
data: [runs/demos_w]
validation_data: []
eval_every: 0
out: runs/scratch_small_ba_w
steps: 7500
unroll_cache: true
precision: auto
