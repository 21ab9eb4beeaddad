"""The paper's agent: ResNet vision, the multi-modal transformer (MMT), LSTM memory and the policy heads.

Paper, section "Agent Architecture" and appendix "Agent Architecture" (sizes of the `paper` preset):

    rgb (72, 96, 3) -> ResNet 16-32-64-128-256 -> (5, 6, 256) -> linear -> 30 tokens of 512
    prompt (16), other player's text (16), previous word (1) -> shared embedding E -> 33 tokens of 512
    + 2 learned CLS tokens -> 8-layer 8-head transformer, relative positions -> [CLS1, CLS2, mean] (1536)
    -> 2-layer LSTM 512 -> core = [h1, h2, LSTM input] (2560) -> heads (`training.agent.heads`)

Ours where the appendix says no more: relative positions as learned key embeddings only (the appendix
names "relative position encoding", Shaw et al. 2018; `RelativeSelfAttention`), pre-norm layers with a
final LayerNorm, the LSTM's "1024-dimensional" output read as both layers' h, and the Language Matching
classifier's single hidden layer of `aux_hidden` units (the appendix: "a simple MLP classifier head").

Layout is batch-major: inputs are (B, T, ...) (`training.agent.inputs.AgentInputs`). `first` resets the
memory inside an unroll, before the step it marks. PAD text tokens are masked out of attention and of the
mean-pool; the CLS tokens are never masked, so no attention row is empty.
"""

from __future__ import annotations

from typing import NamedTuple

import torch
import torch.nn.functional as F
from torch import nn

from training.agent.configuration import AgentConfig
from training.agent.heads import Generators, HeadOutput, PolicyHeads
from training.agent.inputs import PAD_ID, AgentActions, AgentInputs


class AgentState(NamedTuple):
    """The LSTM memory: h and c, float (B, layers, hidden)."""

    h: torch.Tensor
    c: torch.Tensor


class AgentOutput(NamedTuple):
    """What one pass over a batch of unrolls gives."""

    core: torch.Tensor
    """float (B, T, core_size): the memory output plus its input, read by every head."""
    pooled: torch.Tensor
    """float (B, T, d): the MMT mean-pool (the Language Matching classifier's input)."""
    vision: torch.Tensor
    """float (B, T, visual_tokens, d): the projected ResNet tokens (reused for LM's decoy pass)."""
    state: AgentState
    """The memory after the last step."""


class ResidualBlock(nn.Module):
    """conv 3x3 -> optional max-pool 3x3/2 -> loops of (ReLU, conv, ReLU, conv, + input) -> ReLU
    (appendix "Perception")."""

    def __init__(self, inputs: int, channels: int, pool: bool, loops: int, stride: int = 1) -> None:
        super().__init__()
        self.conv = nn.Conv2d(inputs, channels, 3, stride=stride, padding=1)
        self.pool = nn.MaxPool2d(3, stride=2, padding=1) if pool else nn.Identity()
        self.loops = nn.ModuleList(
            nn.Sequential(
                nn.ReLU(),
                nn.Conv2d(channels, channels, 3, padding=1),
                nn.ReLU(),
                nn.Conv2d(channels, channels, 3, padding=1),
            )
            for _ in range(loops)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.pool(self.conv(x))
        for loop in self.loops:
            x = x + loop(x)
        return F.relu(x)


class ResNet(nn.Module):
    """The visual encoder: uint8 (N, H, W, 3) -> tokens (N, h*w, d)."""

    def __init__(self, config: AgentConfig) -> None:
        super().__init__()
        blocks, inputs = [], 3
        for i, (channels, pool) in enumerate(zip(config.resnet_channels, config.resnet_pool, strict=True)):
            stride = config.stem_stride if i == 0 else 1
            blocks.append(ResidualBlock(inputs, channels, pool, config.residual_loops, stride))
            inputs = channels
        self.blocks = nn.Sequential(*blocks)
        self.project = nn.Linear(inputs, config.d_model)

    def forward(self, rgb: torch.Tensor) -> torch.Tensor:
        x = rgb.permute(0, 3, 1, 2).float() * (1.0 / 255.0)  # (N, 3, H, W)
        x = self.blocks(x)  # (N, C, h, w)
        return self.project(x.flatten(2).transpose(1, 2))  # (N, h*w, d), rows in raster order


class RelativeSelfAttention(nn.Module):
    """Multi-head self-attention with learned relative-position key embeddings (Shaw et al. 2018):
    logit_ij = q_i . (k_j + a_clip(j - i)) / sqrt(d_head). (Shaw et al. also add them to the values; they
    report the keys carry the effect, and we keep the cheaper half: ours, the paper does not say which.)"""

    def __init__(self, d_model: int, heads: int, max_distance: int) -> None:
        super().__init__()
        self.heads, self.d_head, self.max_distance = heads, d_model // heads, max_distance
        self.qkv = nn.Linear(d_model, 3 * d_model)
        self.out = nn.Linear(d_model, d_model)
        self.relative = nn.Embedding(2 * max_distance + 1, self.d_head)
        nn.init.normal_(self.relative.weight, std=self.d_head**-0.5)

    def forward(self, x: torch.Tensor, key_bias: torch.Tensor) -> torch.Tensor:
        """x (N, L, d); key_bias (N, 1, 1, L) with -inf on masked keys -> (N, L, d)."""
        n, length, d = x.shape
        q, k, v = self.qkv(x).view(n, length, 3, self.heads, self.d_head).permute(2, 0, 3, 1, 4)  # (N,H,L,dh)
        position = torch.arange(length, device=x.device)
        offset = (position[None, :] - position[:, None]).clamp(-self.max_distance, self.max_distance)
        rel = self.relative(offset + self.max_distance)  # (L, L, dh): a_{j - i} at [i, j]
        # Written out rather than F.scaled_dot_product_attention: a mask that needs a gradient sends that to
        # its slowest path on CPU (measured 2x slower than this).
        logits = q @ k.transpose(-1, -2) + torch.einsum("nhid,ijd->nhij", q, rel)  # (N, H, L, L)
        y = (logits * self.d_head**-0.5 + key_bias).softmax(-1) @ v  # (N, H, L, dh)
        return self.out(y.transpose(1, 2).reshape(n, length, d))


class TransformerLayer(nn.Module):
    """A pre-norm transformer layer: x + attention(LN x), then x + MLP(LN x)."""

    def __init__(self, config: AgentConfig) -> None:
        super().__init__()
        d = config.d_model
        self.norm1, self.norm2 = nn.LayerNorm(d), nn.LayerNorm(d)
        self.attention = RelativeSelfAttention(d, config.mmt_heads, config.max_relative_distance)
        self.mlp = nn.Sequential(nn.Linear(d, config.mmt_mlp), nn.ReLU(), nn.Linear(config.mmt_mlp, d))

    def forward(self, x: torch.Tensor, key_bias: torch.Tensor) -> torch.Tensor:
        x = x + self.attention(self.norm1(x), key_bias)
        return x + self.mlp(self.norm2(x))


class Agent(nn.Module):
    """The paper's agent; `forward` runs perception and memory, `heads.run` the factorised policy."""

    def __init__(self, config: AgentConfig) -> None:
        super().__init__()
        self.config = config
        d = config.d_model
        self.resnet = ResNet(config)
        self.embedding = nn.Embedding(config.vocab_size, d)  # E: shared by text inputs and the word head
        nn.init.normal_(self.embedding.weight, std=d**-0.5)
        self.cls = nn.Parameter(torch.randn(config.cls_tokens, d) * d**-0.5)
        self.layers = nn.ModuleList(TransformerLayer(config) for _ in range(config.mmt_layers))
        self.norm = nn.LayerNorm(d)
        sizes = [(config.cls_tokens + 1) * d] + [config.lstm_hidden] * (config.lstm_layers - 1)
        self.lstm = nn.ModuleList(nn.LSTMCell(size, config.lstm_hidden) for size in sizes)
        self.heads = PolicyHeads(config, self.embedding)
        # Auxiliary heads (appendix "Unsupervised and Auxiliary Supervised Learning").
        self.lm_classifier = nn.Sequential(
            nn.Linear(d, config.aux_hidden), nn.ReLU(), nn.Linear(config.aux_hidden, 1)
        )
        self.ov_mlp = nn.Sequential(
            nn.Linear(config.core_size, config.aux_hidden), nn.ReLU(), nn.Linear(config.aux_hidden, d)
        )
        # Near chance at init; LM keeps a small random last layer because real and decoy inputs differ
        # little at first (the text is a few of the mean-pool's tokens): a zero layer would barely move.
        nn.init.normal_(self.lm_classifier[-1].weight, std=0.1 * config.aux_hidden**-0.5)
        nn.init.zeros_(self.lm_classifier[-1].bias)
        nn.init.zeros_(self.ov_mlp[-1].weight)
        nn.init.zeros_(self.ov_mlp[-1].bias)
        if config.view_map_weight > 0:  # beyond the paper: training.agent.losses.view_map
            self.view_map_mlp = nn.Sequential(
                nn.Linear(d, config.aux_hidden), nn.ReLU(), nn.Linear(config.aux_hidden, d)
            )
            nn.init.zeros_(self.view_map_mlp[-1].weight)
            nn.init.zeros_(self.view_map_mlp[-1].bias)
        if config.referent_weight > 0:  # beyond the paper: training.agent.referents
            from training.agent.referents import CLASSES

            self.referent_head = nn.Sequential(
                nn.Linear(config.core_size, config.aux_hidden),
                nn.ReLU(),
                nn.Linear(config.aux_hidden, CLASSES),
            )

        if config.bearing_weight > 0:  # beyond the paper: training.agent.referents.referent_bearings
            self.bearing_head = nn.Sequential(
                nn.Linear(config.core_size, config.aux_hidden), nn.ReLU(), nn.Linear(config.aux_hidden, 3)
            )

    def initial_state(self, batch: int) -> AgentState:
        """Returns the memory at an episode's start for `batch` streams."""
        zeros = torch.zeros(batch, self.config.lstm_layers, self.config.lstm_hidden, device=self.cls.device)
        return AgentState(zeros, zeros.clone())

    # ------------------------------------------------------------------------------------------- stages
    def encode_vision(self, rgb: torch.Tensor) -> torch.Tensor:
        """uint8 (B, T, H, W, 3) -> visual tokens (B, T, V, d)."""
        b, t = rgb.shape[:2]
        if not self.config.vision_input:
            rgb = torch.zeros_like(rgb)  # B(no vis.): the ResNet sees a black image
        return self.resnet(rgb.reshape(b * t, *rgb.shape[2:])).view(b, t, self.config.visual_tokens, -1)

    def integrate(
        self, vision: torch.Tensor, prompt: torch.Tensor, other: torch.Tensor, prev_word: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Returns the MMT's [CLS1, CLS2, mean-pool] (B, T, 3d) and its mean-pool (B, T, d)."""
        b, t, v, d = vision.shape
        text = torch.cat([prompt, other, prev_word.unsqueeze(-1)], -1).reshape(b * t, -1)  # (N, 33)
        if not self.config.language_input:
            text = torch.full_like(text, PAD_ID)  # B(no lang.)
        cls = self.cls.expand(b * t, -1, -1)  # (N, 2, d)
        x = torch.cat([vision.reshape(b * t, v, d), self.embedding(text), cls], 1)  # (N, L, d)
        keep = torch.cat(
            [
                text.new_ones(b * t, v, dtype=torch.bool),
                text != PAD_ID,
                text.new_ones(b * t, cls.shape[1], dtype=torch.bool),
            ],
            1,
        )  # (N, L)
        key_bias = torch.zeros(keep.shape, dtype=x.dtype, device=x.device)
        key_bias = key_bias.masked_fill(~keep, float("-inf"))[:, None, None, :]
        for layer in self.layers:
            x = layer(x, key_bias)
        x = self.norm(x)
        n_cls = cls.shape[1]
        weights = keep[:, :-n_cls].to(x.dtype).unsqueeze(-1)  # (N, L - 2, 1)
        pooled = (x[:, :-n_cls] * weights).sum(1) / weights.sum(1)  # (N, d): over unmasked non-CLS tokens
        features = torch.cat([x[:, -n_cls:].reshape(b * t, -1), pooled], -1)  # (N, 3d)
        return features.view(b, t, -1), pooled.view(b, t, d)

    def memory(
        self, features: torch.Tensor, first: torch.Tensor, state: AgentState
    ) -> tuple[torch.Tensor, AgentState]:
        """Runs the LSTM over time, resetting where `first`; returns core (B, T, core_size) and the state."""
        h = list(state.h.unbind(1))  # layers x (B, H)
        c = list(state.c.unbind(1))
        outputs = []
        for t in range(features.shape[1]):
            keep = (~first[:, t]).to(features.dtype).unsqueeze(-1)  # (B, 1)
            x = features[:, t]
            layer_out = []
            for i, cell in enumerate(self.lstm):
                h[i], c[i] = cell(x, (h[i] * keep, c[i] * keep))
                x = h[i]
                layer_out.append(h[i])
            outputs.append(torch.cat(layer_out, -1))  # (B, layers * H)
        lstm_out = torch.stack(outputs, 1)  # (B, T, layers * H)
        return torch.cat([lstm_out, features], -1), AgentState(torch.stack(h, 1), torch.stack(c, 1))

    def forward(self, inputs: AgentInputs, state: AgentState) -> AgentOutput:
        """Runs perception, the MMT and memory over (B, T) steps from `state`."""
        vision = self.encode_vision(inputs.rgb)
        features, pooled = self.integrate(vision, inputs.prompt, inputs.other, inputs.prev_word)
        core, state = self.memory(features, inputs.first, state)
        return AgentOutput(core=core, pooled=pooled, vision=vision, state=state)

    def policy(
        self,
        output: AgentOutput,
        inputs: AgentInputs,
        actions: AgentActions | None = None,
        generator: Generators = None,
    ) -> HeadOutput:
        """Scores `actions` (BC) or samples actions from the heads."""
        return self.heads.run(output.core, inputs.step_features, inputs.spoke, actions, generator)


def parameter_count(module: nn.Module) -> int:
    """Returns the number of distinct parameters (the tied embedding counted once)."""
    return sum(p.numel() for p in module.parameters())
