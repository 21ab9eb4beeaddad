# finetune_bgra_small_50min_allreplay.yaml with the reward model unregularised (no RandAugment, no Language
# Matching: BG's discriminator), every setter still replayed; the agent keeps its auxiliary losses (the ·A).
# Why: with every setter replayed the regularised reward model stayed at chance, while BG's unregularised
# one separated at once - but BG's agent batches held the agent's own setter. The paper regularises its
# discriminator, so this is a deviation. Measured: D stayed at 0.50 / 0.50 for all 792 steps, and the arm
# is not measurably ahead of B·A (docs/experiments/interactive-50min.md).
#   playroom train configs/experiments/finetune_bgra_small_50min_allreplay_unreg.yaml
base: finetune_bgra_small_50min_allreplay.yaml
out: runs/finetune_bgra_small_50min_allreplay_unreg
discriminator_overrides: {lm_weight: 0.0, augment: false}
