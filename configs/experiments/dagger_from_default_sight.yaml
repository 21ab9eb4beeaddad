# DAgger as `dagger_from_w_answers.yaml` (issue 25; `make dagger-sight-vs-bundled`), with two changes: it
# starts from the bundled policy itself (training/policies/default: `small` B·A, 800 demonstrations, 7,500
# steps), and the expert, fetching an object, labels a grab whenever that object is the agent's grasp target
# (`dagger_grab_on_sight`), where before it walked on to about 0.8 m and aimed there: the condensed arm had
# the object under its reticle and never grabbed it in 19 of its 80 lift and position probe episodes, and
# the expert had labelled those states "walk on" (docs/experiments/solver-competence.md, "DAgger from the
# bundled policy, the expert grabbing on sight"). A 3,600 s budget, as the arms before (3,613 s); probed
# and paired with the bundled policy.
base: dagger_from_w_answers.yaml
out: runs/dagger_default_sight
init_from: training/policies/default
time_budget_s: 3600
dagger_grab_on_sight: true
