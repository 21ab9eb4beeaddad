# finetune_bgra_small.yaml with each of the 2 online actors playing 4 rooms side by side, its agent steps
# (solvers and agent setters of all 4) batched in one forward (`actor_envs`; the paper's online actors play
# 4 rooms each, appendix "Actors"). `playroom bench train`: ~2x the actor's solver steps per second. Same 15
# minutes, data and probes: the equal wall-clock table's BGR·A row with cheaper actors
# (docs/experiments/interactive-15min.md).
base: finetune_bgra_small.yaml
out: runs/finetune_bgra4_small
actor_envs: 4
