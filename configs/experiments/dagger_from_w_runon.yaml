# DAgger as `dagger_from_w.yaml` (issue 25; `make dagger-runon-vs-bc`), but a replayed episode runs on past
# its recording to episode_steps (30 s) with the setter silent, so that the expert's labels reach the grab,
# the lift and the answer of an agent slower than its demonstrator: with episodes that end where their
# demonstrations did, the expert labelled no grab and no answer word in 1,200 steps
# (docs/experiments/solver-competence.md, "DAgger against BC at equal CPU time"). Same budget, same pairing.
base: dagger_from_w.yaml
out: runs/dagger_from_w_runon
replay_ends_with_recording: false
