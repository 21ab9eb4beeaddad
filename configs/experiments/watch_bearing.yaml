# The referent-bearing loss (beyond the paper; `agent.bearing_weight`, docs/experiments/solver-competence.md,
# "Where the near episodes look"): watch_bearing_control.yaml plus a head on the core that says in which
# direction from the view axis the instruction's referent lies, in view or not, from the simulator's
# positions. Weight 5: its chord error is about the angle in radians (0.35 at 20 degrees), so at 5 it weighs
# ~1-2 of a total BC loss of ~12, as the referent loss did at weight 3 (ours, not tuned).
#   playroom train configs/experiments/watch_bearing.yaml                  (or `make watch-bearing`)
base: watch_bearing_control.yaml
out: runs/watch_bearing
agent: {bearing_weight: 5.0}
