# One change at a time from the bundled solver (docs/experiments/solver-competence.md, "One change at a
# time"): bundled_small_ba_d.yaml (the same weights, 1,000 demonstrations and budget) plus the privileged
# referent loss (`agent.referent_weight`, beyond the paper: which cell of the view holds what the
# instruction names, or not in view; a training-only head). The pair measures the referent loss alone.
# Ours: referent_weight 3 (about the motor term's size when it starts).
base: bundled_small_ba_d.yaml
out: runs/bundled_small_ba_dr
agent: {referent_weight: 3.0}
