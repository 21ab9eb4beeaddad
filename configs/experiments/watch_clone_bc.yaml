# The BC control of dagger_from_watch_clone.yaml (`make dagger-watch-clone`): the watching clone's last
# checkpoint (scratch_small_ba_watch.yaml, 7,500 steps) trained on by BC on its own demonstrations with a
# fresh optimiser for the DAgger arm's 3,600 s of training, on the same machine.
base: scratch_small_ba_watch.yaml
out: runs/watch_clone_bc
init_from: runs/scratch_small_ba_watch/checkpoints/step_00007500
steps: 100000
time_budget_s: 3600
