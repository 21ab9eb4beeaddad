# AgentConfig preset 'tiny'; regenerate: python -m training.agent.configuration configs/agent
image_height: 72
image_width: 96
vocab_size: 556
text_tokens: 16
step_features: 3
stem_stride: 2
resnet_channels:
- 8
- 8
- 8
resnet_pool:
- true
- true
- true
residual_loops: 1
d_model: 32
mmt_layers: 1
mmt_heads: 2
mmt_mlp: 32
max_relative_distance: 64
cls_tokens: 2
lstm_layers: 2
lstm_hidden: 32
head_hidden: 32
look_levels: 5
look_lstm: 16
aux_hidden: 32
language_weight: 50.0
motor_weight: 1.0
lm_weight: 1.0
ov_weight: 20.0
referent_weight: 0.0
vision_input: true
language_input: true
