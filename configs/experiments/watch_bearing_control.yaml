# The control arm of the referent-bearing loss (docs/experiments/solver-competence.md, "Where the near
# episodes look"): the watching clone (scratch_small_ba_watch.yaml) at its 5,000-step milestone, trained on
# for 1,000 more steps on the same demonstrations with a fresh optimiser, exactly as watch_bearing.yaml but
# without the bearing head. Same seed, so the same unrolls in the same order.
#   playroom train configs/experiments/watch_bearing_control.yaml          (or `make watch-bearing`)
base: scratch_small_ba_watch.yaml
out: runs/watch_bearing_control
init_from: runs/scratch_small_ba_watch/checkpoints/step_00005000
steps: 1000
