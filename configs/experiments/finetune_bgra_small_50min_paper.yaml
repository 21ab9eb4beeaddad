# Issue 29's measurement: finetune_bgra_small_50min.yaml (the README's 50-minute BGR·A arm, which pinned the
# settings it was measured with) with the paper's four settings instead: the agent acts at 15 Hz, each action
# held 2 steps, on demonstrations strided by skipping every other step (appendix "GAIL Data Processing");
# V-trace ratios per policy head (appendix "Reinforcement Learning"); the reward model's buffer e_{t-16} ...
# e_t, 9 slots at stride 2, reaching back across unroll starts (appendix "Buffered Memory"). The same
# demonstrations, parent, 50-minute budget and float32. Paired with the 50-minute BGR·A and B·A arms on probe
# seeds 1 and 2, `make paper-settings-arm`.
base: finetune_bgra_small_50min.yaml
out: runs/finetune_bgra_small_50min_paper
action_repeat: 2
stride_mode: skip
vtrace_ratios: per_head
discriminator_overrides: {history: 9, history_stride: 2, carry_history: true}
