# One change at a time from the bundled solver (docs/experiments/solver-competence.md, "One change at a
# time"): bundled_small_ba_d.yaml (the same weights, 1,000 demonstrations and budget) plus the
# Object-in-View map (`agent.view_map_weight`, beyond the paper: the step's Object-in-View pair asked of
# every visual token, whether it is seen in that token's cell of the view; a training-only head on the
# ResNet's tokens, labelled from the simulator's positions). The pair measures the map alone.
# Ours: view_map_weight 20, the paper's Object-in-View weight (the map's loss is a mean over the 30 cells).
base: bundled_small_ba_d.yaml
out: runs/bundled_small_ba_dv
agent: {view_map_weight: 20.0}
