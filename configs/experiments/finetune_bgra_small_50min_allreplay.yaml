# finetune_bgra_small_50min.yaml with setter replay in every online episode (both actors) instead of half.
# Why: the agent's own setter is the bundled solver policy, which as setter says ~1 word in half its
# episodes, so the interactive half of the RL episodes carry no usable instruction and the reward model can
# tell them from demonstrations by the setter's words alone. With every setter replayed, the only
# difference left between positives and negatives is the solver's behaviour. A deviation from the paper's
# BGR·A (setter replay in half the episodes; its appendix "Actors" says online actors were all interactive,
# all setter replay or half each, without saying which run had which). Measured: the reward model stayed at
# chance and the arm is not measurably ahead of B·A (docs/experiments/interactive-50min.md).
#   playroom train configs/experiments/finetune_bgra_small_50min_allreplay.yaml
base: finetune_bgra_small_50min.yaml
out: runs/finetune_bgra_small_50min_allreplay
setter_replay: 1.0
