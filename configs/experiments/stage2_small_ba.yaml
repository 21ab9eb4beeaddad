# A second BC stage for the bundled solver, measured and not bundled (docs/experiments/stage2-bc.md): the
# bundled policy fine-tuned by BC on 1,500 fresh demonstrations it never saw, with a held-out set. The
# bundled run was overfitting its 800 episodes, so this stage adds data, not epochs.
#   playroom generate --answers phrase --episodes 300 --out runs/demos3 --workers 2 --seed 14 \
#     --prompts go lift "position object" "question about colour" "question about existence" count
#   playroom generate --answers phrase --episodes 300 --out runs/demos4 --workers 2 --seed 15 --prompts (the same)
#   playroom generate --answers phrase --episodes 900 --out runs/demos5 --workers 2 --seed 22 --prompts (the same)
#   playroom generate --answers phrase --episodes 25 --out runs/demos_val --workers 2 --seed 16 --prompts (the same)
#   OMP_NUM_THREADS=2 playroom train configs/experiments/stage2_small_ba.yaml   (or `make stage2-policy`)
# It ran with `time_budget_s: 5700` (95 minutes on a 2-core machine), which ended it at step 2,534: 1.0M
# frames, 8.7 passes over the 116,650 solver steps left after no-op condensing. `steps: 2534` replays
# exactly that run (training is bit-identical given the steps), starting from the bundled policy (weights
# SHA-256 0bf9bc2a...).
base: ../train/bundled_small_ba.yaml
data: [runs/demos3/session-0000, runs/demos3/session-0001, runs/demos3/session-0002, runs/demos3/session-0003, runs/demos3/session-0004, runs/demos3/session-0005, runs/demos3/session-0006, runs/demos3/session-0007, runs/demos3/session-0008, runs/demos3/session-0009, runs/demos3/session-0010, runs/demos3/session-0011, runs/demos4/session-0000, runs/demos4/session-0001, runs/demos4/session-0002, runs/demos4/session-0003, runs/demos4/session-0004, runs/demos4/session-0005, runs/demos4/session-0006, runs/demos4/session-0007, runs/demos4/session-0008, runs/demos4/session-0009, runs/demos4/session-0010, runs/demos4/session-0011, runs/demos5/session-0000, runs/demos5/session-0001, runs/demos5/session-0002, runs/demos5/session-0003, runs/demos5/session-0004, runs/demos5/session-0005, runs/demos5/session-0006, runs/demos5/session-0007, runs/demos5/session-0008, runs/demos5/session-0009, runs/demos5/session-0010, runs/demos5/session-0011, runs/demos5/session-0012, runs/demos5/session-0013, runs/demos5/session-0014, runs/demos5/session-0015, runs/demos5/session-0016, runs/demos5/session-0017, runs/demos5/session-0018, runs/demos5/session-0019, runs/demos5/session-0020, runs/demos5/session-0021, runs/demos5/session-0022, runs/demos5/session-0023, runs/demos5/session-0024, runs/demos5/session-0025, runs/demos5/session-0026, runs/demos5/session-0027, runs/demos5/session-0028, runs/demos5/session-0029, runs/demos5/session-0030, runs/demos5/session-0031, runs/demos5/session-0032, runs/demos5/session-0033, runs/demos5/session-0034, runs/demos5/session-0035]
validation_data: [runs/demos_val/session-0000]
eval_every: 1000
out: runs/stage2_small_ba
init_from: training/policies/default
steps: 2534
frames_on_disk: true
keep_checkpoints: 3
