"""SARL's value network in torch, with CrowdNav's layout and state-dict names (so the published weights
load as they are).

``mlp1`` 13 -> 150 -> 100 (ReLU after both) embeds each robot-human pair; ``mlp2`` 100 -> 100 -> 50 (ReLU
between) gives its feature; ``attention`` 200 -> 100 -> 100 -> 1 scores [embedding, mean embedding over
the humans] (softmax over the humans); the attention-weighted sum of the features (50) joined with the
robot's 6 numbers goes through ``mlp3`` 56 -> 150 -> 100 -> 100 -> 1, the state's value.

``forward(state, mask=None)``: state (B, N, 13); mask (B, N) bool, True for real humans, lets one batch
hold scenes with different numbers of humans (padded rows are left out of the mean and of the softmax;
with no mask every row counts). CrowdNav multiplies ``exp(score)`` by ``score != 0`` as its padding mask;
with unpadded input that differs from a plain softmax only for a score of exactly 0.0.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn

from planner.sarl.encoding import JOINT_DIM, SELF_DIM


def mlp(input_dim: int, dims: tuple[int, ...], last_relu: bool = False) -> nn.Sequential:
    layers: list[nn.Module] = []
    sizes = (input_dim,) + tuple(dims)
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i != len(sizes) - 2 or last_relu:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


@dataclass(frozen=True)
class NetworkConfig:
    mlp1_dims: tuple[int, ...] = (150, 100)
    mlp2_dims: tuple[int, ...] = (100, 50)
    attention_dims: tuple[int, ...] = (100, 100, 1)
    mlp3_dims: tuple[int, ...] = (150, 100, 100, 1)

    def to_dict(self) -> dict:
        return {k: list(v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "NetworkConfig":
        try:
            cfg = cls(**{k: tuple(int(x) for x in d[k]) for k in ("mlp1_dims", "mlp2_dims", "attention_dims", "mlp3_dims")})
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"bad SARL network config {d!r}: {exc}") from None
        if cfg.attention_dims[-1] != 1 or cfg.mlp3_dims[-1] != 1:
            raise ValueError("the attention and mlp3 stacks must end in 1 unit")
        return cfg


class ValueNetwork(nn.Module):
    def __init__(self, config: NetworkConfig | None = None):
        super().__init__()
        self.config = cfg = config or NetworkConfig()
        self.mlp1 = mlp(JOINT_DIM, cfg.mlp1_dims, last_relu=True)
        self.mlp2 = mlp(cfg.mlp1_dims[-1], cfg.mlp2_dims)
        self.attention = mlp(2 * cfg.mlp1_dims[-1], cfg.attention_dims)
        self.mlp3 = mlp(cfg.mlp2_dims[-1] + SELF_DIM, cfg.mlp3_dims)

    def forward(self, state: torch.Tensor, mask: torch.Tensor | None = None, return_weights: bool = False):
        b, n, _ = state.shape
        if mask is None or bool(mask.all()):
            e = self.mlp1(state)  # (B, N, H1)
            feat = self.mlp2(e)  # (B, N, H2)
            mean = e.mean(dim=1, keepdim=True)
            mask = None
        else:  # only the real rows go through the per-human layers (about half the work of a padded batch)
            real = self.mlp1(state[mask])
            e = state.new_zeros((b, n, real.shape[1])).masked_scatter(mask.unsqueeze(2), real)
            f = self.mlp2(real)
            feat = state.new_zeros((b, n, f.shape[1])).masked_scatter(mask.unsqueeze(2), f)
            m = mask.to(e.dtype).unsqueeze(2)
            mean = e.sum(dim=1, keepdim=True) / m.sum(dim=1, keepdim=True).clamp_min(1.0)
        scores = self.attention(torch.cat([e, mean.expand(b, n, e.shape[2])], dim=2)).squeeze(2)  # (B, N)
        if mask is not None:
            scores = scores.masked_fill(~mask, float("-inf"))
        weights = torch.softmax(scores, dim=1)
        pooled = (weights.unsqueeze(2) * feat).sum(dim=1)
        value = self.mlp3(torch.cat([state[:, 0, :SELF_DIM], pooled], dim=1))
        return (value, weights) if return_weights else value
