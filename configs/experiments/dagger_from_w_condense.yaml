# DAgger as `dagger_from_w_runon.yaml` (issue 25; `make dagger-condense-vs-bc`), and the online solver plays
# as it does in the probes: its idle runs condensed past their second step, those steps left out of its
# unrolls as BC's preprocessing leaves them out of demonstrations (`online_condense_noops: 2`). Stepped
# every step, the clone idled in the online actors as it never does in the probes and reached none of the
# expert's grab phases in 6 setter-replay episodes (seed 11); condensed, it reached the grab in two
# (docs/experiments/solver-competence.md, "What the expert labels"). Same budget, same pairing.
base: dagger_from_w_runon.yaml
out: runs/dagger_from_w_condense
online_condense_noops: 2
