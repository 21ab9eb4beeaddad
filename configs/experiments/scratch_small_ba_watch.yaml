# Fetching by watching, cloned from scratch (docs/experiments/solver-competence.md, "Fetching by watching
# from scratch, 3,000 steps"): the one-word recipe (scratch_small_ba_w.yaml) with one change, the
# demonstrations' fetch.
# runs/demos_watch has the rooms and prompts of runs/demos_w (seed 41, one-word answers) with the expert
# fetching by watching (`--fetch watch`: the gaze pitched toward the object on every step of the walk, the
# grab as soon as it is the grasp target); the setter reacts to the solver, so the actions are not the same.
# Its step-3,000 checkpoint (a `keep_every` milestone) pairs with scratch_small_ba_w's at 3,000 steps, and
# its last, 7,500 steps, with the bundled policy. bf16 where native (`precision: auto`).
#   playroom generate --episodes 1000 --out runs/demos_watch --seed 41 --answers word --fetch watch \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom train configs/experiments/scratch_small_ba_watch.yaml       (or `make watch-scratch`)
base: scratch_small_ba_w.yaml
data: [runs/demos_watch]
out: runs/scratch_small_ba_watch
