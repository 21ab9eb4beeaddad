# finetune_bgra_small_50min.yaml with the reward model's encoder (ResNet, word embedding, MMT) started from
# the bundled policy's (`reward_init_from`; the discriminator's MMT MLP widened to the agent's 256 so it
# copies) instead of untrained. Why: in 50 minutes the untrained reward model took ~500 of its ~700 steps
# to start telling demonstrations from the agent, so most of the RL ran on a reward near chance. Beyond
# the paper (its reward model trains from scratch); the copy is a start, not a share: the two models train
# apart. Measured: it separated no sooner, and the arm is not measurably ahead of B·A
# (docs/experiments/interactive-50min.md).
#   playroom train configs/experiments/finetune_bgra_small_50min_rminit.yaml
base: finetune_bgra_small_50min.yaml
out: runs/finetune_bgra_small_50min_rminit
reward_init_from: training/policies/default
discriminator_overrides: {mmt_mlp: 256}
