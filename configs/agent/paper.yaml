# AgentConfig preset 'paper'; regenerate: python -m training.agent.configuration configs/agent
image_height: 72
image_width: 96
vocab_size: 556
text_tokens: 16
step_features: 3
stem_stride: 1
resnet_channels:
- 16
- 32
- 64
- 128
- 256
resnet_pool:
- false
- true
- true
- true
- true
residual_loops: 2
d_model: 512
mmt_layers: 8
mmt_heads: 8
mmt_mlp: 512
max_relative_distance: 64
cls_tokens: 2
lstm_layers: 2
lstm_hidden: 512
head_hidden: 512
look_levels: 5
look_lstm: 100
aux_hidden: 512
language_weight: 50.0
motor_weight: 1.0
lm_weight: 1.0
ov_weight: 20.0
vision_input: true
language_input: true
