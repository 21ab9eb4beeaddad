# DAgger from the watching clone (issue 25; `make dagger-watch-clone`): dagger_from_default_watch.yaml's
# settings (run on, condensed, the answer labelled until said, the expert and the demonstrations fetching by
# watching) started from scratch_small_ba_watch.yaml's last checkpoint (7,500 steps) instead of the bundled
# policy. On the bundled policy's own states the watching expert labelled no grab in 6,000 online steps; on
# this clone's it labelled 5, and reached its grab skill in two of the three lift episodes it met
# (`python tools/dagger_labels.py runs/scratch_small_ba_watch/checkpoints/step_00007500 runs/demos_watch
# --seed 11 --unrolls 120 --run-on --condense --answer-until-said --fetch watch --trace --json`;
# docs/experiments/solver-competence.md, "DAgger from the watching clone"). A 3,600 s budget as before;
# paired with its start and with watch_clone_bc.yaml, the same clone trained on by BC for as long.
base: dagger_from_default_watch.yaml
out: runs/dagger_watch_clone
init_from: runs/scratch_small_ba_watch/checkpoints/step_00007500
