"""Model inputs from position histories, shared by training (windows) and the planner (observations).

All in torch, batched over rows. ``x_hist`` (B, L, 2) agent positions oldest first, last row = x_T, NaN
where unknown; ``r_enc`` (B, L, 2) the robot position at t + dt aligned with each history row t.
"""

from __future__ import annotations

import numpy as np
import torch


PROX_SCALE_M = 2.0  # decay length of the close-range robot feature
PROX_CORE_M = 0.5  # softens its direction at zero distance


def robot_dim(robot_vel: bool = False, robot_prox: bool = False) -> int:
    """Number of robot input columns: relative position, (robot velocity), (close-range vector)."""
    return 2 + 2 * bool(robot_vel) + 2 * bool(robot_prox)


def robot_columns(rel: torch.Tensor, vel: torch.Tensor | None = None, prox: bool = False) -> torch.Tensor:
    """Robot input columns (..., robot_dim) from ``rel`` = robot minus agent (..., 2) and, for
    ``robot_vel`` models, ``vel`` = the robot's displacement over the step being predicted (..., 2).

    The close-range vector ``rel / sqrt(d^2 + c^2) * exp(-d / PROX_SCALE_M)`` points at the robot with a
    length that is ~1 next to it and ~0 beyond a few metres: the relative position normalised by its
    dataset-wide std (~10 m) leaves close-range geometry squeezed near zero, this one spreads it out.
    """
    parts = [rel]
    if vel is not None:
        parts.append(vel.expand_as(rel))
    if prox:
        d = torch.linalg.norm(rel, dim=-1, keepdim=True)
        parts.append(rel / torch.sqrt(d * d + PROX_CORE_M**2) * torch.exp(-d / PROX_SCALE_M))
    return torch.cat(parts, dim=-1) if len(parts) > 1 else rel


SOCIAL_DIM = 4


def social_features(pos: np.ndarray) -> np.ndarray:
    """Pooled neighbour features of every agent at every time, (A, S, 2) positions (NaN unknown) ->
    (A, S, SOCIAL_DIM): ``sum_j w_j rel_j / sqrt(d_j^2 + c^2)`` and ``sum_j w_j (v_j - v_i)`` over the
    other agents j seen at that time, ``rel_j`` = x_j - x_i, ``d_j = |rel_j|``, ``w_j = exp(-d_j / PROX_SCALE_M)``,
    ``v`` = displacement since the previous step (terms with an unknown v are left out). Zero with
    nobody near, NaN where the agent itself is unknown. Used in the encoder only (histories are known
    exactly in training and planning alike)."""
    pos = np.asarray(pos, dtype=np.float64)
    a, s = pos.shape[:2]
    vel = np.full_like(pos, np.nan)
    vel[:, 1:] = pos[:, 1:] - pos[:, :-1]
    out = np.zeros((a, s, SOCIAL_DIM))
    for i in range(a):
        rel = pos - pos[i]  # (A, S, 2)
        d = np.linalg.norm(rel, axis=-1, keepdims=True)
        w = np.exp(-d / PROX_SCALE_M)
        w[i] = 0.0
        w = np.nan_to_num(w, nan=0.0)
        out[i, :, :2] = (np.nan_to_num(rel / np.sqrt(d * d + PROX_CORE_M**2)) * w).sum(0)
        dv = vel - vel[i]
        out[i, :, 2:] = (np.nan_to_num(dv) * w).sum(0)
    out[~np.isfinite(pos).all(-1)] = np.nan
    return out


def encoder_features(x_hist: torch.Tensor, r_enc: torch.Tensor | None, kind: torch.Tensor | None = None,
                     r_vel: torch.Tensor | None = None, prox: bool = False, social: torch.Tensor | None = None):
    """-> feats (B, L-2, F), valid (B, L-2) bool (a suffix per row), first_disp (B, 2), p0 (B, 2).

    Encoder step i (1..L-2) gets [x_i - x_{i-1}, robot_columns(r_{i+dt} - x_i, v_i)]; the decoder's
    first input is x_{L-1} - x_{L-2} (0 when unknown). ``valid`` is forced to be a suffix (left padding).
    ``r_vel`` (B, L, 2): the robot's displacement r_{i+1} - r_i for each row i (``robot_vel`` models);
    ``social`` (B, L, SOCIAL_DIM): ``social_features`` of each row (``social`` models), after the robot.
    ``kind`` (B, 1) is-vehicle flags become a last constant column.
    """
    disp = x_hist[:, 1:] - x_hist[:, :-1]  # (B, L-1, 2)
    enc = disp[:, :-1]
    parts = [enc]
    if r_enc is not None:
        vel = None if r_vel is None else r_vel[:, 1:-1]
        parts.append(robot_columns(r_enc[:, 1:-1] - x_hist[:, 1:-1], vel, prox))
    if social is not None:
        parts.append(social[:, 1:-1].to(enc.dtype))
    if kind is not None:
        parts.append(kind.view(-1, 1, 1).expand(-1, enc.shape[1], 1).to(enc.dtype))
    feats = torch.cat(parts, dim=-1)
    ok = torch.isfinite(feats).all(dim=-1)
    # suffix: a step is valid only if it and every later step are valid
    valid = torch.flip(torch.cumprod(torch.flip(ok, [1]).to(torch.int8), dim=1), [1]).bool()
    first = torch.nan_to_num(disp[:, -1], nan=0.0)
    p0 = x_hist[:, -1]
    return torch.nan_to_num(feats, nan=0.0), valid, first, p0


MIN_HEADING_DISP = 1e-3  # m per step: slower agents keep the world frame (no heading to align with)


def heading_frame(disp: torch.Tensor) -> torch.Tensor:
    """(..., 2) last displacement -> (..., 2) (cos, sin) of the agent's heading; (1, 0) when it stands
    (or is unknown). ``to_frame(x, f)`` rotates world vectors into that frame, ``from_frame`` back."""
    d = torch.nan_to_num(disp, nan=0.0)
    n = torch.linalg.norm(d, dim=-1, keepdim=True)
    moving = n > MIN_HEADING_DISP
    unit = torch.where(moving, d / n.clamp_min(MIN_HEADING_DISP), torch.zeros_like(d))
    return unit + torch.where(moving, torch.zeros_like(d), torch.tensor([1.0, 0.0], dtype=d.dtype))


def to_frame(x: torch.Tensor, frame: torch.Tensor) -> torch.Tensor:
    """World vectors x (B, ..., 2) -> the frames (B, 2) of each row: R(-theta) x."""
    c, s = (frame[:, i].view(-1, *([1] * (x.dim() - 2))) for i in (0, 1))
    return torch.stack([c * x[..., 0] + s * x[..., 1], -s * x[..., 0] + c * x[..., 1]], dim=-1)


def from_frame(x: torch.Tensor, frame: torch.Tensor) -> torch.Tensor:
    """Frame vectors x (B, ..., 2) -> world: R(theta) x."""
    c, s = (frame[:, i].view(-1, *([1] * (x.dim() - 2))) for i in (0, 1))
    return torch.stack([c * x[..., 0] - s * x[..., 1], s * x[..., 0] + c * x[..., 1]], dim=-1)


def rotate_gaussian(sigma: torch.Tensor, rho: torch.Tensor, frame: torch.Tensor):
    """Bivariate Gaussians (sigma (M, 2), rho (M,)) given in the frames (M, 2) -> world (sigma, rho)."""
    c, s = frame[:, 0], frame[:, 1]
    a, b = sigma[:, 0] ** 2, sigma[:, 1] ** 2
    cxy = rho * sigma[:, 0] * sigma[:, 1]
    xx = c * c * a - 2 * c * s * cxy + s * s * b
    yy = s * s * a + 2 * c * s * cxy + c * c * b
    xy = c * s * (a - b) + (c * c - s * s) * cxy
    sx, sy = xx.clamp_min(1e-12).sqrt(), yy.clamp_min(1e-12).sqrt()
    return torch.stack([sx, sy], dim=-1), (xy / (sx * sy)).clamp(-0.999999, 0.999999)


def robot_positions_with_lookahead(robot_hist: np.ndarray, dt: int) -> np.ndarray:
    """(H, 2) robot history -> (H, 2) robot position at t + dt for each history row t.

    Rows beyond the present (needed for dt >= 2 at the newest rows) are extrapolated at the robot's
    last velocity; NaN history stays NaN.
    """
    h = robot_hist.shape[0]
    if dt == 0:
        return robot_hist.copy()
    vel = robot_hist[-1] - robot_hist[-2] if h >= 2 else np.zeros(2)
    vel = np.nan_to_num(vel)
    future = robot_hist[-1] + vel * np.arange(1, dt + 1)[:, None]
    ext = np.concatenate([robot_hist, future], axis=0)
    return ext[dt : dt + h]


def robot_step_displacements(robot_hist: np.ndarray) -> np.ndarray:
    """(H, 2) robot history -> (H, 2) displacement r_{t+1} - r_t per row t (the last row NaN: unknown)."""
    out = np.full_like(np.asarray(robot_hist, dtype=np.float64), np.nan)
    out[:-1] = robot_hist[1:] - robot_hist[:-1]
    return out


def constant_velocity(x_hist: np.ndarray, pred_len: int) -> np.ndarray:
    """(B, L, 2) -> (B, pred_len, 2) constant-velocity extrapolation from the last two positions."""
    v = np.nan_to_num(x_hist[:, -1] - x_hist[:, -2])
    return x_hist[:, -1][:, None, :] + v[:, None, :] * np.arange(1, pred_len + 1)[None, :, None]
