"""The response RNN (Eiffert et al., ICRA 2020): an encoder-decoder LSTM that predicts each agent's next
position as a bivariate Gaussian, given the robot's (future) position.

Coordinates (chosen for generalisation across scenes, see docs/predictor.md):

* every sample is expressed relative to the agent's last observed position ``p0 = x_T``;
* the *agent input* at step t is its displacement ``x_t - x_{t-1}`` (m per control step);
* the *robot input* at step t is ``r_{t+dt} - x_t`` (robot at t + lookahead minus the agent), in the
  decoder ``r - mu_prev`` with ``mu_prev`` the previous predicted mean (``x_T`` at the first step);
* the output at decoder step j is the offset ``x_{T+j} - p0`` (not an increment), so the Gaussians are
  absolute once ``p0`` is added back; with ``residual_cv`` the network's mean is a residual on top of
  the constant-velocity offset ``j * (x_T - x_{T-1})`` (LSTMs do not extrapolate large displacements,
  e.g. cars at 10 m/s, well; the residual form lets them learn only the deviation from CV);
* with ``robot_vel`` the robot input also holds the robot's displacement over the step being predicted
  (r_{t+1} - r_t: its speed and heading, known inside a search tree), with ``robot_prox`` a close-range
  vector towards the robot (``features.robot_columns``); both default off (older checkpoints);
* with ``agent_frame`` all of a sample (inputs, outputs) is rotated into the agent's heading frame at T
  (its last displacement along +x), so "robot ahead / to the left" is the same input for every walking
  direction; predictions are rotated back to the world (``features.from_frame``);
* with ``use_kind`` a last input column says whether the agent is a vehicle (1) or a pedestrian (0);
* inputs are normalised with per-feature mean/std, outputs scaled by one scalar ``target_std``; the
  statistics are part of the model (buffers) and of its checkpoint.

Input layout: ``[disp_x, disp_y, (robot_x, robot_y, (robot_vx, robot_vy), (prox_x, prox_y)), (social x4),
(is_vehicle)]``.

The decoder's first input is the last observed displacement; later agent inputs are zeros in the
normalised space (zero-feed) next to the robot input, in training and inference alike.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import torch
from torch import nn

from planner.predictors.features import SOCIAL_DIM, robot_columns, robot_dim

LOG_SIGMA_MIN, LOG_SIGMA_MAX = -7.0, 4.0
RHO_MAX = 0.995


@dataclass(frozen=True)
class ModelConfig:
    """Architecture. ``lookahead`` None = the variant with no robot input."""

    lookahead: int | None = 1
    hidden: int = 64
    embed: int = 64
    layers: int = 2
    pred_len: int = 8
    min_obs: int = 8
    max_obs: int = 20
    dt: float = 0.2
    use_kind: bool = False
    residual_cv: bool = False
    robot_vel: bool = False
    robot_prox: bool = False
    agent_frame: bool = False
    social: bool = False

    @property
    def uses_robot(self) -> bool:
        return self.lookahead is not None

    @property
    def robot_dim(self) -> int:
        """Robot input columns (0 for the no-robot model)."""
        return robot_dim(self.robot_vel, self.robot_prox) if self.uses_robot else 0

    @property
    def in_dim(self) -> int:
        return 2 + self.robot_dim + SOCIAL_DIM * int(self.social) + int(self.use_kind)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "ModelConfig":
        known = {k: d[k] for k in cls.__dataclass_fields__ if k in d}
        unknown = set(d) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown architecture fields {sorted(unknown)}")
        cfg = cls(**known)
        if cfg.lookahead is not None and not 0 <= int(cfg.lookahead) <= 5:
            raise ValueError(f"lookahead must be None or 0..5, got {cfg.lookahead}")
        return cfg


class ResponseRNN(nn.Module):
    """Shared ReLU embedding -> encoder LSTM (2 layers) -> decoder LSTM (same shape) -> Gaussian head."""

    def __init__(self, config: ModelConfig):
        super().__init__()
        self.config = config
        self.embed = nn.Sequential(nn.Linear(config.in_dim, config.embed), nn.ReLU())
        self.encoder = nn.LSTM(config.embed, config.hidden, num_layers=config.layers)
        self.decoder = nn.LSTM(config.embed, config.hidden, num_layers=config.layers)
        self.head = nn.Linear(config.hidden, 5)
        self.register_buffer("in_mean", torch.zeros(config.in_dim))
        self.register_buffer("in_std", torch.ones(config.in_dim))
        self.register_buffer("target_std", torch.ones(()))

    # ----------------------------------------------------------------- normalisation
    def set_normalisation(self, in_mean, in_std, target_std) -> None:
        self.in_mean.copy_(torch.as_tensor(in_mean, dtype=torch.float32))
        self.in_std.copy_(torch.as_tensor(in_std, dtype=torch.float32).clamp_min(1e-6))
        self.target_std.copy_(torch.as_tensor(float(target_std), dtype=torch.float32).clamp_min(1e-6))

    def normalise(self, feats: torch.Tensor) -> torch.Tensor:
        return (feats - self.in_mean) / self.in_std

    # ----------------------------------------------------------------- encoder
    def encode(self, feats: torch.Tensor, valid: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Encode left-padded raw features.

        feats: (B, S, in_dim) raw (un-normalised) encoder inputs, oldest first; valid: (B, S) bool,
        True on a suffix of each row (left padding). Returns (h, c), each (layers, B, hidden).
        Rows with no valid step get the zero state.
        """
        b, s, _ = feats.shape
        hid = self.config.hidden
        zeros = feats.new_zeros(self.config.layers, b, hid)
        if b == 0 or s == 0:
            return zeros, zeros.clone()
        lengths = valid.sum(dim=1)
        x = self.normalise(torch.nan_to_num(feats)) * valid.unsqueeze(-1)
        # right-align -> left-align so the sequence can be packed
        shift = (s - lengths).unsqueeze(1)
        idx = (torch.arange(s, device=feats.device).unsqueeze(0) + shift).clamp_max(s - 1)
        x = torch.gather(x, 1, idx.unsqueeze(-1).expand(-1, -1, x.shape[-1]))
        e = self.embed(x)
        packed = nn.utils.rnn.pack_padded_sequence(
            e, lengths.clamp_min(1).cpu(), batch_first=True, enforce_sorted=False
        )
        _, (h, c) = self.encoder(packed)
        has = (lengths > 0).to(h.dtype).view(1, b, 1)
        return h * has, c * has

    # ----------------------------------------------------------------- decoder
    def decode_step(self, agent_in: torch.Tensor, robot_rel: torch.Tensor | None, h, c, kind=None, robot_vel=None):
        """One decoder step for a flat batch B.

        agent_in: (B, 2) *normalised* agent input (zeros for zero-feed); robot_rel: (B, 2) raw robot
        minus agent or None (no-robot model); robot_vel: (B, 2) the robot's displacement over this step
        (``robot_vel`` models); kind: (B, 1) is-vehicle flag (``use_kind`` models).
        Returns (raw Gaussian params (B, 5) in normalised units, h, c).
        """
        parts = [agent_in]
        cfg = self.config
        if cfg.uses_robot:
            cols = robot_columns(robot_rel, robot_vel if cfg.robot_vel else None, cfg.robot_prox)
            r = slice(2, 2 + cfg.robot_dim)
            parts.append((cols - self.in_mean[r]) / self.in_std[r])
        if cfg.social:  # neighbours are encoder-only: zeros (normalised) in the decoder, like the agent part
            parts.append(agent_in.new_zeros(agent_in.shape[0], SOCIAL_DIM))
        if self.config.use_kind:
            parts.append(kind)
        x = torch.cat(parts, dim=-1) if len(parts) > 1 else agent_in
        e = self.embed(x)
        out, (h, c) = self.decoder(e.unsqueeze(0), (h, c))
        return self.head(out[0]), h, c

    def normalise_agent(self, disp: torch.Tensor) -> torch.Tensor:
        return (disp - self.in_mean[:2]) / self.in_std[:2]

    # ----------------------------------------------------------------- training forward
    def forward(self, enc_feats, enc_valid, first_disp, robot_future=None, kind=None, robot_vel=None):
        """Teacher-free rollout of the decoder over ``pred_len`` steps (as at inference).

        enc_feats (B, S, in_dim), enc_valid (B, S); first_disp (B, 2) raw last displacement;
        robot_future (B, pred_len, 2) robot positions relative to p0 for decoder steps (r_{T+j-1+dt} - p0);
        kind (B, 1) is-vehicle flag for ``use_kind`` models (its encoder column is part of enc_feats);
        robot_vel (B, pred_len, 2) the robot's displacement over each decoder step (``robot_vel`` models).
        Returns params (B, pred_len, 5): offsets (mu) and log-sigmas in *normalised* units, raw rho.
        """
        h, c = self.encode(enc_feats, enc_valid)
        agent_in = self.normalise_agent(first_disp)
        zero = torch.zeros_like(agent_in)
        mu_prev = torch.zeros_like(first_disp)  # relative to p0, in metres
        outs = []
        scale = self.target_std
        for j in range(self.config.pred_len):
            rel = None
            if self.config.uses_robot:
                rel = robot_future[:, j] - mu_prev
            vel = None if robot_vel is None else robot_vel[:, j]
            g, h, c = self.decode_step(agent_in if j == 0 else zero, rel, h, c, kind, vel)
            if self.config.residual_cv:
                g = torch.cat([g[:, :2] + (j + 1) * first_disp / scale, g[:, 2:]], dim=1)
            outs.append(g)
            mu_prev = (g[:, :2] * scale).detach()
        return torch.stack(outs, dim=1)


def gaussian_params(raw: torch.Tensor, scale: torch.Tensor):
    """Raw head outputs (..., 5) -> (mu (...,2), sigma (...,2), rho (...)) in metres (mu relative to p0)."""
    mu = raw[..., :2] * scale
    sigma = torch.exp(raw[..., 2:4].clamp(LOG_SIGMA_MIN, LOG_SIGMA_MAX)) * scale
    rho = torch.tanh(raw[..., 4]) * RHO_MAX
    return mu, sigma, rho


def gaussian_nll(raw: torch.Tensor, target: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
    """Mean bivariate-Gaussian negative log-likelihood, in normalised units.

    raw (..., 5) head outputs; target (..., 2) offsets already divided by target_std.
    """
    mu = raw[..., :2]
    log_s = raw[..., 2:4].clamp(LOG_SIGMA_MIN, LOG_SIGMA_MAX)
    s = torch.exp(log_s)
    rho = torch.tanh(raw[..., 4]) * RHO_MAX
    z = (target - mu) / s
    one_m = 1.0 - rho**2
    q = (z[..., 0] ** 2 + z[..., 1] ** 2 - 2.0 * rho * z[..., 0] * z[..., 1]) / one_m
    nll = math.log(2 * math.pi) + log_s.sum(-1) + 0.5 * torch.log(one_m) + 0.5 * q
    if mask is None:
        return nll.mean()
    m = mask.to(nll.dtype)
    return (nll * m).sum() / m.sum().clamp_min(1.0)
