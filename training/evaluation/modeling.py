"""The transformer evaluation model (appendix "Evaluation models", model RC·S·Tr) and its losses.

Inputs are embedded into one sequence [dummy x2, frames x F, instruction x 16, answer x 10], each element
plus a segment embedding (4: dummy, video, instruction, answer) and a position embedding (time order), and
passed through GPT-2-style blocks with standard (unmasked) attention and no dropout; padding ids are
masked out of attention. The mean of the non-dummy outputs, concatenated with the dummy outputs, goes
through an MLP to the success logit; optional heads score language matching (ELM) and the success frame.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from training.evaluation.configuration import EvalModelConfig

FRAME_HEIGHT, FRAME_WIDTH = 72, 96
"""The solver's first-person frames (`sim.SimConfig.view_size`)."""
SEGMENT_DUMMY, SEGMENT_VIDEO, SEGMENT_INSTRUCTION, SEGMENT_ANSWER = range(4)


class TemporalShift(nn.Module):
    """Shifts 1/8 of the channels one frame back and 1/8 one frame forward in time (TSM, lin2019tsm).

    The paper's TSM ResNet variants (appendix "Evaluation models": "a TSM ResNet, which adds a temporal
    shift module inside the residual block") let each frame's features see its neighbours'.
    """

    def __init__(self, num_frames: int, fold_div: int = 8) -> None:
        super().__init__()
        self.num_frames, self.fold_div = num_frames, fold_div

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        n, c, h, w = x.shape
        x = x.reshape(n // self.num_frames, self.num_frames, c, h, w)  # (B, F, C, H, W)
        fold = c // self.fold_div
        out = torch.zeros_like(x)
        out[:, 1:, :fold] = x[:, :-1, :fold]  # from the previous frame
        out[:, :-1, fold : 2 * fold] = x[:, 1:, fold : 2 * fold]  # from the next frame
        out[:, :, 2 * fold :] = x[:, :, 2 * fold :]
        return out.reshape(n, c, h, w)


class _Basic(nn.Module):
    def __init__(self, inputs: int, channels: int, stride: int, shift: TemporalShift | None = None) -> None:
        super().__init__()
        self.shift = shift
        self.conv1 = nn.Conv2d(inputs, channels, 3, stride, 1, bias=False)
        self.norm1 = nn.GroupNorm(1, channels)
        self.conv2 = nn.Conv2d(channels, channels, 3, 1, 1, bias=False)
        self.norm2 = nn.GroupNorm(1, channels)
        self.skip = (
            nn.Conv2d(inputs, channels, 1, stride, bias=False) if (stride, inputs) != (1, channels) else None
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = x if self.shift is None else self.shift(x)  # shift on the residual branch, as TSM does
        y = self.norm2(self.conv2(F.relu(self.norm1(self.conv1(y)))))
        return F.relu(y + (x if self.skip is None else self.skip(x)))


class _Bottleneck(nn.Module):
    def __init__(self, inputs: int, channels: int, stride: int) -> None:
        super().__init__()
        mid = channels // 4
        self.body = nn.Sequential(
            nn.Conv2d(inputs, mid, 1, bias=False), nn.BatchNorm2d(mid), nn.ReLU(),
            nn.Conv2d(mid, mid, 3, stride, 1, bias=False), nn.BatchNorm2d(mid), nn.ReLU(),
            nn.Conv2d(mid, channels, 1, bias=False), nn.BatchNorm2d(channels),
        )  # fmt: skip
        self.skip = (
            nn.Sequential(nn.Conv2d(inputs, channels, 1, stride, bias=False), nn.BatchNorm2d(channels))
            if (stride, inputs) != (1, channels)
            else nn.Identity()
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.relu(self.body(x) + self.skip(x))


class AgentVision(nn.Module):
    """A trained agent's ResNet, frozen, with a learned projection of all its visual tokens to d_model.

    A deviation from the appendix's ResNet-50 trained with the model: on a few thousand scripted episodes a
    frame encoder trained from scratch does not learn which coloured object is where, while the agent's
    ResNet was trained on its demonstrations with the Object-in-View loss to know exactly that.
    """

    def __init__(self, config: EvalModelConfig) -> None:
        super().__init__()
        from training.agent.configuration import AgentConfig
        from training.agent.modeling import ResNet

        agent = AgentConfig.from_dict(config.agent_vision)
        self.tokens, self.width = agent.visual_tokens, agent.d_model
        self.resnet = ResNet(agent).requires_grad_(False)
        self.project = nn.Linear(agent.visual_tokens * agent.d_model, config.d_model)
        self.attention = None
        if config.instruction_attention:
            d = config.d_model
            self.token_project = nn.Linear(agent.d_model, d)
            self.token_position = nn.Parameter(torch.randn(agent.visual_tokens, d) * 0.02)
            self.query = nn.Linear(d, d)
            self.attention = nn.MultiheadAttention(d, config.heads, batch_first=True)

    def train(self, mode: bool = True) -> AgentVision:
        super().train(mode)
        self.resnet.eval()  # frozen: never in training mode
        return self

    @torch.no_grad()
    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Returns (N, V * d_agent): the frozen encoder's visual tokens of (N, 3, H, W) frames in [-0.5, 0.5]."""
        rgb = ((x + 0.5) * 255.0).round().clamp(0, 255).to(torch.uint8)  # the agent's own input
        return self.resnet(rgb.permute(0, 2, 3, 1)).flatten(1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.project(self.features(x))

    def embed(self, features: torch.Tensor) -> torch.Tensor:
        """Returns frame embeddings of (B, F, V*d_agent) features: (B, F, d), or with instruction attention
        (B, F, 1 + V, d): the whole-view projection followed by the V projected tokens for `read_out`."""
        whole = self.project(features)
        if self.attention is None:
            return whole
        tokens = self.token_project(features.unflatten(-1, (self.tokens, self.width))) + self.token_position
        return torch.cat([whole[:, :, None], tokens], dim=2)

    def read_out(self, video: torch.Tensor, words: torch.Tensor) -> torch.Tensor:
        """Returns (B, F, d): each frame's whole-view embedding plus the attention read-out of its tokens,
        queried by `words`, the mean embedding (B, d) of the instruction's words."""
        b, f, v, d = video.shape
        query = self.query(words)[:, None, None].expand(b, f, 1, d).reshape(b * f, 1, d)
        tokens = video[:, :, 1:].reshape(b * f, v - 1, d)
        read, _ = self.attention(query, tokens, tokens, need_weights=False)
        return video[:, :, 0] + read.reshape(b, f, d)


def vision_network(config: EvalModelConfig) -> nn.Module:
    """Returns the frame encoder: (N, 3, H, W) float -> (N, d_model)."""
    if config.vision == "agent":
        return AgentVision(config)
    if config.vision == "resnet50":
        # ResNet-50 (he2016deep) with its classifier replaced by a d_model-dimensional output (appendix).
        layers: list[nn.Module] = [
            nn.Conv2d(3, 64, 7, 2, 3, bias=False), nn.BatchNorm2d(64), nn.ReLU(), nn.MaxPool2d(3, 2, 1),
        ]  # fmt: skip
        inputs = 64
        for channels, blocks, stride in ((256, 3, 1), (512, 4, 2), (1024, 6, 2), (2048, 3, 2)):
            for b in range(blocks):
                layers.append(_Bottleneck(inputs, channels, stride if b == 0 else 1))
                inputs = channels
    else:
        layers, inputs = [], 3
        for channels in config.cnn_channels:
            shift = TemporalShift(config.num_frames) if config.temporal_shift else None
            layers.append(_Basic(inputs, channels, 2, shift))
            inputs = channels
    rows, columns = config.spatial_grid
    layers += [
        nn.AdaptiveAvgPool2d((rows, columns)),
        nn.Flatten(),
        nn.Linear(inputs * rows * columns, config.d_model),
    ]
    return nn.Sequential(*layers)


def _mlp(inputs: int, hidden: tuple[int, ...], outputs: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    for width in hidden:
        layers += [nn.Linear(inputs, width), nn.ReLU()]
        inputs = width
    return nn.Sequential(*layers, nn.Linear(inputs, outputs))


class EvalModel(nn.Module):
    """Scores an episode's success from its frames, the setter's instruction and the solver's first answer."""

    def __init__(self, config: EvalModelConfig) -> None:
        super().__init__()
        from sim import language

        if config.vocab_size < len(language.VOCAB):
            raise ValueError(
                f"EvalModelConfig.vocab_size {config.vocab_size} < {len(language.VOCAB)} words of sim.language"
            )
        self.config = config
        d = config.d_model
        self.vision = vision_network(config)
        # Separate lookup tables for the two texts (appendix: "a separate learnable parameter lookup").
        self.instruction_embedding = nn.Embedding(config.vocab_size, d)
        self.answer_embedding = nn.Embedding(config.vocab_size, d)
        self.dummy = nn.Parameter(torch.randn(config.dummy_tokens, d) * 0.02)
        self.segment_embedding = nn.Embedding(4, d)
        self.position_embedding = nn.Embedding(config.sequence_length, d)
        block = nn.TransformerEncoderLayer(
            d, config.heads, 4 * d, dropout=0.0, activation="gelu", batch_first=True, norm_first=True
        )
        self.transformer = nn.TransformerEncoder(block, config.layers, enable_nested_tensor=False)
        self.final_norm = nn.LayerNorm(d)
        pooled = d * (1 + config.dummy_tokens)
        self.success_head = _mlp(pooled, config.mlp_hidden, 1)
        self.elm_head = None if config.elm_shared_head else _mlp(pooled, config.mlp_hidden, 1)
        self.frame_head = (
            _mlp(pooled, config.mlp_hidden, config.num_frames + 1) if config.success_frame_head else None
        )
        segments = (
            [SEGMENT_DUMMY] * config.dummy_tokens
            + [SEGMENT_VIDEO] * config.num_frames
            + [SEGMENT_INSTRUCTION] * config.instruction_tokens
            + [SEGMENT_ANSWER] * config.answer_tokens
        )
        self.register_buffer("segments", torch.tensor(segments), persistent=False)

    def _pixels(self, frames: torch.Tensor) -> torch.Tensor:
        """Returns (B*F, 3, H, W) float in [-0.5, 0.5] of uint8 (B, F, H, W, 3) frames, pooled by frame_pool."""
        b, f = frames.shape[:2]
        # (B*F, 3, H, W), contiguous: the permuted view is channels-last, and torch's CPU backward of an
        # adaptive average pool to a grid (spatial_grid) on a channels-last input with a contiguous gradient
        # crashes the process (heap corruption seen with 512 frames of 64x5x6; cf. pytorch/pytorch#194803).
        x = frames.reshape(b * f, *frames.shape[2:]).permute(0, 3, 1, 2).contiguous().float() / 255.0
        pool = self.config.frame_pool
        if x.shape[-2] == FRAME_HEIGHT and pool > 1:
            x = F.avg_pool2d(x, pool)
        return x - 0.5

    def frozen_features(self, frames: torch.Tensor) -> torch.Tensor:
        """Returns float (B, F, V*d): the frozen agent encoder's tokens of uint8 (B, F, H, W, 3) frames.

        Vision "agent" only. They never change while training, so the trainer computes them once per example
        and passes them to `encode_frames` in place of the frames (the same result, without the ResNet).
        """
        if not isinstance(self.vision, AgentVision):
            raise ValueError(
                f"frozen_features: vision {self.config.vision!r} is trained; only 'agent' is frozen"
            )
        return self.vision.features(self._pixels(frames)).reshape(*frames.shape[:2], -1)

    def encode_frames(self, frames: torch.Tensor) -> torch.Tensor:
        """Returns (B, F, d) frame embeddings of uint8 (B, F, H, W, 3) frames (already pooled or not), or of
        float (B, F, V*d) `frozen_features` for vision "agent"; with `instruction_attention` (B, F, 1 + V, d),
        which `pooled` reads out with the instruction."""
        b, f = frames.shape[:2]
        if frames.is_floating_point():
            if not isinstance(self.vision, AgentVision) or frames.ndim != 3:
                raise ValueError(
                    f"encode_frames: float input {tuple(frames.shape)}; pass uint8 (B, F, H, W, 3) frames "
                    "(or, for vision 'agent', its (B, F, V*d) frozen_features)"
                )
            return self.vision.embed(frames.float())
        if isinstance(self.vision, AgentVision):
            return self.vision.embed(self.frozen_features(frames))
        return self.vision(self._pixels(frames)).reshape(b, f, -1)

    def pooled(self, video: torch.Tensor, instruction: torch.Tensor, answer: torch.Tensor) -> torch.Tensor:
        """Returns (B, d * (1 + dummies)): the transformer's pooled output for embedded video (`encode_frames`)
        and text ids."""
        b = video.shape[0]
        c = self.config
        words = self.instruction_embedding(instruction)  # (B, 16, d)
        if video.ndim == 4:  # (B, F, 1 + V, d): instruction attention reads each frame's tokens
            real = (instruction != 0).float()[..., None]
            query = (words * real).sum(1) / real.sum(1).clamp(min=1.0)
            video = self.vision.read_out(video, query)
        tokens = torch.cat(
            [
                self.dummy.expand(b, -1, -1),
                video,
                words,
                self.answer_embedding(answer),
            ],
            dim=1,
        )  # (B, L, d)
        positions = torch.arange(c.sequence_length, device=tokens.device)
        tokens = (
            tokens + self.segment_embedding(self.segments)[None] + self.position_embedding(positions)[None]
        )
        pad = torch.cat(
            [
                torch.zeros(b, c.dummy_tokens + c.num_frames, dtype=torch.bool, device=tokens.device),
                instruction == 0,
                answer == 0,
            ],
            dim=1,
        )  # (B, L): True = padding, left out of attention and of the mean
        out = self.final_norm(self.transformer(tokens, src_key_padding_mask=pad))
        keep = (~pad[:, c.dummy_tokens :]).float()[..., None]  # (B, L - dummies, 1)
        mean = (out[:, c.dummy_tokens :] * keep).sum(1) / keep.sum(1).clamp(min=1.0)
        return torch.cat([mean, out[:, : c.dummy_tokens].flatten(1)], dim=1)

    def forward(
        self, frames: torch.Tensor, instruction: torch.Tensor, answer: torch.Tensor
    ) -> dict[str, torch.Tensor]:
        """Returns {"logit": (B,), "frame_logits": (B, F + 1) if the head is on} for a batch of episodes."""
        pooled = self.pooled(self.encode_frames(frames), instruction.long(), answer.long())
        out = {"logit": self.success_head(pooled)[:, 0]}
        if self.frame_head is not None:
            out["frame_logits"] = self.frame_head(pooled)
        return out

    def elm_logit(self, video: torch.Tensor, instruction: torch.Tensor, answer: torch.Tensor) -> torch.Tensor:
        """Returns (B,) logits that the instruction belongs to the video (for L_ELM)."""
        pooled = self.pooled(video, instruction.long(), answer.long())
        head = self.success_head if self.elm_head is None else self.elm_head
        return head(pooled)[:, 0]


class EvalEnsemble(nn.Module):
    """Members of one config, trained from different seeds; their success probabilities are averaged.

    A deviation from the appendix's single model: five single `small` runs on the same data scored
    0.816-0.846 balanced accuracy on the same 525 held-out episodes (docs/experiments/evaluation-model.md),
    a spread as large as the gap to the 85% goal; five averaged scored 0.862 on 350 of them, above each
    member. With vision "agent" the frozen ResNet (the same in every member; each member's copy is saved)
    encodes the frames once.
    """

    def __init__(self, config: EvalModelConfig, members: int) -> None:
        super().__init__()
        if members < 2:
            raise ValueError(f"EvalEnsemble members: {members}; need >= 2 (one model is an EvalModel)")
        self.config = config
        self.members = nn.ModuleList(EvalModel(config) for _ in range(members))

    def forward(
        self, frames: torch.Tensor, instruction: torch.Tensor, answer: torch.Tensor
    ) -> dict[str, torch.Tensor]:
        """Returns {"logit": (B,)}: the logit of the members' mean success probability."""
        if self.config.vision == "agent" and not frames.is_floating_point():
            frames = self.members[0].frozen_features(frames)  # (B, F, V*d), shared by every member
        p = torch.stack([torch.sigmoid(m(frames, instruction, answer)["logit"]) for m in self.members])
        return {"logit": torch.logit(p.mean(0), eps=1e-7)}


def shifted_instructions(
    instruction: torch.Tensor, chosen: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """Returns (instructions with the chosen rows' replaced by the next chosen row's, matched targets).

    The appendix's ELM augmentation: shuffle the instruction of half of the successful episodes, keep the
    video and answer. A row whose borrowed instruction has the same ids as its own is still a match.
    """
    out = instruction.clone()
    rows = torch.nonzero(chosen).flatten()
    if len(rows) >= 2:
        out[rows] = instruction[rows.roll(1)]
    matched = (out == instruction).all(dim=1)
    return out, matched.float()


def losses(
    model: EvalModel,
    frames: torch.Tensor,
    instruction: torch.Tensor,
    answer: torch.Tensor,
    label: torch.Tensor,
    success_frame: torch.Tensor,
    generator: torch.Generator,
) -> dict[str, torch.Tensor]:
    """Returns the loss terms of one batch: "ev" (BCE), "elm", "frame" (if on), and their "total".

    L_ELM is computed on the batch's successful episodes only, half of them with a shifted instruction
    (paper Eq. ELM and appendix "Losses"); the success-frame cross entropy also on successes only.
    """
    c = model.config
    video = model.encode_frames(frames)  # (B, F, d): shared by the success and ELM passes
    instruction, answer, label = instruction.long(), answer.long(), label.float()
    pooled = model.pooled(video, instruction, answer)
    logit = model.success_head(pooled)[:, 0]
    out = {"ev": F.binary_cross_entropy_with_logits(logit, label), "logit": logit.detach()}
    total = (1.0 - c.elm_weight) * out["ev"]
    positives = torch.nonzero(label > 0.5).flatten()
    if c.elm_weight > 0 and len(positives) >= 2:
        chosen = torch.rand(len(positives), generator=generator) < 0.5
        if chosen.sum() < 2:
            chosen[:2] = True
        shifted, matched = shifted_instructions(instruction[positives], chosen)
        elm = model.elm_logit(video[positives], shifted, answer[positives])
        out["elm"] = F.binary_cross_entropy_with_logits(elm, matched)
        total = total + c.elm_weight * out["elm"]
    if model.frame_head is not None and len(positives):
        frame_logits = model.frame_head(pooled[positives])
        out["frame"] = F.cross_entropy(frame_logits, success_frame[positives].long())
        total = total + c.success_frame_weight * out["frame"]
    out["total"] = total
    return out
