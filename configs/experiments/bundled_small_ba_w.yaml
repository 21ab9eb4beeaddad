# Answer words alone (docs/experiments/solver-competence.md, "Answer words"): arm `d`
# (bundled_small_ba_d.yaml) with one change, the demonstrations' answers. runs/demos_w is runs/demos_d
# regenerated with `--answers word`: the same seed plays the same 1,000 episodes, frame for frame and action
# for action, and only the solver's colour, existence and count answers differ ("red" where demos_d has
# "it is red", "three" for "there are three"). The same unrolls in the same order, the same 932 steps `d`
# reached in its 75-minute budget, in float32 as `d` ran: the two arms differ in their word targets alone.
#   playroom generate --episodes 1000 --out runs/demos_w --seed 41 --answers word --prompts go lift \
#     "position object" "question about colour" "question about existence" count
#     (held out: --episodes 40 --out runs/demos_wval --seed 32 --answers word, the same prompts)
#   playroom train configs/experiments/bundled_small_ba_w.yaml
base: bundled_small_ba_d.yaml
data: [runs/demos_w]
validation_data: [runs/demos_wval]
out: runs/bundled_small_ba_w
steps: 932
time_budget_s: 0
