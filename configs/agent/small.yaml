# AgentConfig preset 'small'; regenerate: python -m training.agent.configuration configs/agent
image_height: 72
image_width: 96
vocab_size: 556
text_tokens: 16
step_features: 3
stem_stride: 2
resnet_channels:
- 16
- 32
- 32
resnet_pool:
- true
- true
- true
residual_loops: 2
d_model: 128
mmt_layers: 2
mmt_heads: 4
mmt_mlp: 256
max_relative_distance: 64
cls_tokens: 2
lstm_layers: 1
lstm_hidden: 256
head_hidden: 128
look_levels: 5
look_lstm: 64
aux_hidden: 128
language_weight: 50.0
motor_weight: 1.0
lm_weight: 1.0
ov_weight: 20.0
referent_weight: 0.0
vision_input: true
language_input: true
