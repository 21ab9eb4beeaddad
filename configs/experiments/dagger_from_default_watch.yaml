# DAgger as `dagger_from_w_answers.yaml` (issue 25; `make dagger-watch-vs-bundled`: run on, condensed, the
# answer labelled until said), with three changes. It starts from the bundled policy itself
# (training/policies/default: `small` B·A, 800 demonstrations, 7,500 steps). Its demonstrations and its
# expert fetch by watching (`playroom generate --fetch watch`, `dagger_fetch: watch`): the object kept in
# view on the way and grabbed as soon as it is the grasp target. Walking to 0.8 m looking ahead, as before,
# the expert lost a floor object from view ~1.9 m out and walked the last metre blind; the bundled policy,
# labelled that way, never once had the object under its reticle in the lift and position episodes of
# 6,000 online steps (docs/experiments/solver-competence.md, "Fetching by watching"). runs/demos_watch has
# the rooms and prompts of runs/demos_w (seed 41, 1,000 episodes), played that way. A 3,600 s budget, as the
# arms before (3,613 s); probed and paired with the bundled policy.
base: dagger_from_w_answers.yaml
out: runs/dagger_default_watch
data: [runs/demos_watch]
init_from: training/policies/default
time_budget_s: 3600
dagger_fetch: watch
