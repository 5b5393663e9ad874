"""The response RNN behind the planner's :class:`~planner.types.Predictor` / ``StatePool`` protocol.

A search tree's hidden states live in one :class:`RNNStatePool` of preallocated tensors indexed by node
id; :meth:`RNNPredictor.step` advances K nodes x N agents in ONE batched decoder call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from planner.predictors.features import (
    SOCIAL_DIM,
    encoder_features,
    heading_frame,
    robot_columns,
    robot_positions_with_lookahead,
    robot_step_displacements,
    social_features,
    to_frame,
)
from planner.predictors.response_rnn import LOG_SIGMA_MAX, LOG_SIGMA_MIN, RHO_MAX, ResponseRNN
from planner.types import VEHICLE, Gaussians, Observation


@dataclass
class RNNStates:
    """Hidden states of K nodes for the same N agents (opaque to the planner).

    h, c: (layers, K*N, hidden); agent_in: (K*N, 2) normalised agent input of the next decoder step
    (the last observed displacement at the root, zeros afterwards); pos: (K, N, 2) the agents' latest
    (predicted mean) positions, world frame; p0: (N, 2) the agents' observed positions at the root;
    bias: (N, embed) per-agent embedding bias holding the agent-kind input (``use_kind`` models) or None;
    base: (K, N, 2) constant-velocity position at the node's depth (``residual_cv`` models: the mean is
    base + residual); vel: (N, 2) the agents' last observed displacement per step; frame: (N, 2) cos, sin
    of each agent's heading frame (``agent_frame`` models: the network sees and predicts in that frame).
    """

    h: torch.Tensor
    c: torch.Tensor
    agent_in: torch.Tensor
    pos: torch.Tensor
    p0: torch.Tensor
    bias: torch.Tensor | None = None
    base: torch.Tensor | None = None
    vel: torch.Tensor | None = None
    frame: torch.Tensor | None = None

    @property
    def k(self) -> int:
        return self.pos.shape[0]

    @property
    def n(self) -> int:
        return self.pos.shape[1]


class RNNStatePool:
    """Preallocated per-node state tensors: h/c (layers, capacity, N, hidden), agent_in/pos (capacity, N, 2)."""

    def __init__(self, capacity: int, root: RNNStates):
        if root.k != 1:
            raise ValueError(f"root state must hold one node, got {root.k}")
        n, layers, hid = root.n, root.h.shape[0], root.h.shape[-1]
        self.capacity, self.n, self.p0, self.hid, self.bias = int(capacity), n, root.p0, hid, root.bias
        self.vel, self.frame = root.vel, root.frame
        # Uninitialised on purpose: a node's slot is written (expansion) before it is ever read, and
        # zeroing ~20k nodes x N agents x 2 x 2 x 64 floats costs up to a second per decision.
        self.base = None if root.base is None else torch.empty(capacity, n, 2)
        self.h = torch.empty(layers, capacity, n, hid)
        self.c = torch.empty(layers, capacity, n, hid)
        self.agent_in = torch.empty(capacity, n, 2)
        self.pos = torch.empty(capacity, n, 2)
        self.write(np.array([0]), root)

    def reset(self, root: RNNStates) -> None:
        """Reuse this pool for a new root (same N agents): the planner keeps one pool across decisions,
        so its pages stay mapped instead of faulting in again every decision."""
        if root.k != 1 or root.n != self.n:
            raise ValueError(f"root must hold 1 node x {self.n} agents, got {root.k} x {root.n}")
        if (root.base is None) != (self.base is None):
            raise ValueError("root state and pool disagree on the constant-velocity base")
        self.p0, self.bias, self.vel, self.frame = root.p0, root.bias, root.vel, root.frame
        self.write(np.array([0]), root)

    def _index(self, nodes) -> torch.Tensor:
        idx = torch.from_numpy(np.asarray(nodes, dtype=np.int64).reshape(-1))
        if idx.numel() and (int(idx.min()) < 0 or int(idx.max()) >= self.capacity):
            raise IndexError(f"node ids must be in 0..{self.capacity - 1}")
        return idx

    def read(self, nodes) -> RNNStates:
        idx = self._index(nodes)
        k, layers = idx.numel(), self.h.shape[0]
        return RNNStates(
            h=self.h.index_select(1, idx).view(layers, k * self.n, self.hid),
            c=self.c.index_select(1, idx).view(layers, k * self.n, self.hid),
            agent_in=self.agent_in.index_select(0, idx).view(k * self.n, 2),
            pos=self.pos.index_select(0, idx),
            p0=self.p0,
            bias=self.bias,
            base=None if self.base is None else self.base.index_select(0, idx),
            vel=self.vel,
            frame=self.frame,
        )

    def write(self, nodes, states: RNNStates) -> None:
        idx = self._index(nodes)
        k, layers = idx.numel(), self.h.shape[0]
        if states.k != k or states.n != self.n:
            raise ValueError(f"states hold {states.k} nodes x {states.n} agents, expected {k} x {self.n}")
        self.h.index_copy_(1, idx, states.h.view(layers, k, self.n, self.hid))
        self.c.index_copy_(1, idx, states.c.view(layers, k, self.n, self.hid))
        self.agent_in.index_copy_(0, idx, states.agent_in.view(k, self.n, 2))
        self.pos.index_copy_(0, idx, states.pos)
        if self.base is not None:
            self.base.index_copy_(0, idx, states.base)


class _FrameOps:
    """Per-agent rotations of one root's heading frames (N, 2), precomputed once per root: vectors as
    one broadcast multiply + sum, covariances with the double-angle form (few kernels on the hot path)."""

    def __init__(self, frame: torch.Tensor):
        self.frame = frame
        c, s = frame[:, 0], frame[:, 1]
        self.to_world = torch.stack([torch.stack([c, -s], -1), torch.stack([s, c], -1)], -2)  # (N, 2, 2)
        self.to_local = self.to_world.transpose(1, 2).contiguous()
        self.c2, self.s2 = (c * c - s * s), 2 * c * s  # (N,)

    @staticmethod
    def rotate(x: torch.Tensor, mat: torch.Tensor) -> torch.Tensor:
        """(K, N, 2) vectors times the per-agent (N, 2, 2) matrices."""
        return (x.unsqueeze(-2) * mat).sum(-1)

    def gaussian_to_world(self, sigma: torch.Tensor, rho: torch.Tensor, k: int):
        """sigma (K*N, 2), rho (K*N,) in the agents' frames -> world (same shapes)."""
        n = self.frame.shape[0]
        var = sigma.square().view(k, n, 2)
        cxy = (rho * sigma[:, 0] * sigma[:, 1]).view(k, n)
        half, dif = 0.5 * (var[..., 0] + var[..., 1]), 0.5 * (var[..., 0] - var[..., 1])
        u = dif * self.c2 - cxy * self.s2
        sig = torch.stack([half + u, half - u], -1).clamp_min_(1e-12).sqrt_()
        xy = dif * self.s2 + cxy * self.c2
        rho_w = (xy / (sig[..., 0] * sig[..., 1])).clamp_(-0.999999, 0.999999)
        return sig.view(k * n, 2), rho_w.view(k * n)


class RNNPredictor:
    """Predictor protocol over a trained :class:`ResponseRNN` (inference only, CPU).

    Lookahead dt = 0 uses ``robot_now``, dt = 1 ``robot_next``; dt >= 2 (evaluation models) extrapolates
    ``robot_next`` at the step's velocity, since the tree knows only one step ahead.
    """

    def __init__(self, model: ResponseRNN, name: str | None = None, meta: dict | None = None):
        self.model = model.eval()
        for p in self.model.parameters():
            p.requires_grad_(False)
        self.config = model.config
        self.lookahead = model.config.lookahead
        self.name = name or ("rnn" if self.lookahead is None else f"rnn-dt{self.lookahead}")
        self.meta = meta or {}
        self._zeros: dict[int, torch.Tensor] = {}
        self._frames: _FrameOps | None = None
        self._fuse()

    def _fuse(self) -> None:
        """Fold the robot-input normalisation into the embedding and the output scale into the head, so
        the hot path is embed -> LSTM -> head with no extra element-wise passes. Same maths as
        ``ResponseRNN.decode_step`` + ``gaussian_params``."""
        m = self.model
        with torch.no_grad():
            lin = m.embed[0]
            w, b = lin.weight.clone(), lin.bias.clone()
            if self.config.uses_robot:
                r = slice(2, 2 + self.config.robot_dim)
                std, mean = m.in_std[r], m.in_mean[r]
                b -= (w[:, r] * (mean / std)).sum(1)
                w[:, r] /= std
            if self.config.social:  # encoder-only columns: the decoder's input there is 0, drop them
                k0 = 2 + self.config.robot_dim
                w = torch.cat([w[:, :k0], w[:, k0 + SOCIAL_DIM :]], dim=1)
            if self.config.use_kind:  # kind enters as a per-agent bias, built at the root
                self._w_kind = w[:, -1].clone()
                w = w[:, :-1]
            self._w_in_t, self._b_in = w.t().contiguous(), b
            scale = float(m.target_std)
            hw, hb = m.head.weight.clone(), m.head.bias.clone()
            hw[:2] *= scale
            hb[:2] *= scale
            hb[2:4] += math.log(scale)
            self._w_out_t, self._b_out = hw.t().contiguous(), hb
            self._ls_lo, self._ls_hi = LOG_SIGMA_MIN + math.log(scale), LOG_SIGMA_MAX + math.log(scale)

    def _frame_ops(self, frame: torch.Tensor) -> _FrameOps:
        """Rotations of this root's agent frames (``agent_frame`` models), cached per root."""
        if self._frames is None or self._frames.frame is not frame:
            self._frames = _FrameOps(frame)
        return self._frames

    # ----------------------------------------------------------------- root
    def encode(self, agent_history: np.ndarray, robot_history: np.ndarray | None, is_vehicle=None) -> RNNStates:
        """(N, H, 2) agent and (H, 2) robot histories (oldest first, NaN unknown) -> root state (K = 1).
        ``is_vehicle`` (N,) flags (default: all pedestrians) feed models trained with ``use_kind``."""
        cfg = self.config
        hist = np.asarray(agent_history, dtype=np.float64)
        if hist.ndim != 3 or hist.shape[-1] != 2:
            raise ValueError(f"agent_history must be (N, H, 2), got {hist.shape}")
        hist = hist[:, -cfg.max_obs :]
        n, length = hist.shape[:2]
        r_enc = r_vel = None
        if cfg.uses_robot:
            rob = np.asarray(robot_history, dtype=np.float64)[-cfg.max_obs :]
            if rob.shape != (length, 2):
                raise ValueError(f"robot_history must be ({length}, 2), got {rob.shape}")
            r_enc = torch.from_numpy(np.broadcast_to(robot_positions_with_lookahead(rob, cfg.lookahead), (n, length, 2)).astype(np.float32))
            if cfg.robot_vel:
                r_vel = torch.from_numpy(np.broadcast_to(robot_step_displacements(rob), (n, length, 2)).astype(np.float32))
        x = torch.from_numpy(hist.astype(np.float32))
        kind = None
        if cfg.use_kind:
            flags = np.zeros(n) if is_vehicle is None else np.asarray(is_vehicle, dtype=np.float64).reshape(n)
            kind = torch.from_numpy(flags.astype(np.float32)).view(n, 1)
        with torch.inference_mode():
            if length < 2:  # no displacement known at all
                x = torch.cat([x, x], dim=1)
                if r_enc is not None:
                    r_enc = torch.cat([r_enc, r_enc], dim=1)
                if r_vel is not None:
                    r_vel = torch.cat([r_vel, r_vel], dim=1)
            soc = None
            if cfg.social:
                soc = torch.from_numpy(social_features(hist).astype(np.float32))
                if length < 2:
                    soc = torch.cat([soc, soc], dim=1)
            frame = None
            if cfg.agent_frame:  # issue 10: the network works in each agent's heading frame
                frame = heading_frame(x[:, -1] - x[:, -2])
                p0_world, first_world = x[:, -1].clone(), torch.nan_to_num(x[:, -1] - x[:, -2])
                x = to_frame(x, frame)
                r_enc = None if r_enc is None else to_frame(r_enc, frame)
                r_vel = None if r_vel is None else to_frame(r_vel, frame)
                soc = None if soc is None else torch.cat([to_frame(soc[..., i : i + 2], frame) for i in (0, 2)], -1)
            feats, valid, first, p0 = encoder_features(x, r_enc, kind, r_vel, cfg.robot_prox, soc)
            h, c = self.model.encode(feats, valid)
            agent_in = self.model.normalise_agent(first)
            bias = None if kind is None else self._b_in + kind * self._w_kind
        p0 = p0.clone()
        if frame is not None:  # the states' positions stay in the world frame
            p0, first = p0_world, first_world
        base = vel = None
        if cfg.residual_cv:
            base, vel = p0.view(1, n, 2).clone(), first.clone()
        return RNNStates(h=h, c=c, agent_in=agent_in, pos=p0.view(1, n, 2).clone(), p0=p0, bias=bias, base=base, vel=vel,
                         frame=frame)

    def root(self, obs: Observation) -> RNNStates:
        return self.encode(obs.agent_history, obs.robot_history, np.asarray(obs.agent_kind) == VEHICLE)

    def make_pool(self, capacity: int, root_state: RNNStates) -> RNNStatePool:
        return RNNStatePool(capacity, root_state)

    # ----------------------------------------------------------------- hot path
    def _robot(self, robot_now: np.ndarray, robot_next: np.ndarray) -> np.ndarray:
        dt = self.lookahead
        if dt == 0:
            return robot_now
        if dt == 1:
            return robot_next
        return robot_next + (dt - 1) * (robot_next - robot_now)

    def step(self, states: RNNStates, robot_now: np.ndarray, robot_next: np.ndarray) -> tuple[RNNStates, Gaussians]:
        k, n = states.k, states.n
        if n == 0:
            e = np.zeros((k, 0, 2))
            return states, Gaussians(mu=e, sigma=e.copy(), rho=np.zeros((k, 0)))
        with torch.inference_mode():
            if self.lookahead is not None:
                r = self._robot(np.asarray(robot_now), np.asarray(robot_next))
                r = torch.from_numpy(np.ascontiguousarray(r, dtype=np.float32)).view(k, 1, 2)
                rel = r - states.pos
                if self.config.robot_vel or self.config.robot_prox or states.frame is not None:  # issue 10
                    vel = None
                    if self.config.robot_vel:
                        v = np.asarray(robot_next, dtype=np.float32) - np.asarray(robot_now, dtype=np.float32)
                        vel = torch.from_numpy(np.ascontiguousarray(v)).view(k, 1, 2).expand(k, n, 2)
                    if states.frame is not None:
                        fo = self._frame_ops(states.frame)
                        rel = fo.rotate(rel, fo.to_local)
                        vel = None if vel is None else fo.rotate(vel, fo.to_local)
                    rel = robot_columns(rel, vel, self.config.robot_prox)
                x = torch.cat([states.agent_in, rel.reshape(k * n, -1)], dim=1)
            else:
                x = states.agent_in
            if states.bias is None:
                e = torch.relu(torch.addmm(self._b_in, x, self._w_in_t))
            else:
                e = torch.relu((x @ self._w_in_t).view(k, n, -1) + states.bias).view(k * n, -1)
            out, (h, c) = self.model.decoder(e.unsqueeze(0), (states.h, states.c))
            g = torch.addmm(self._b_out, out[0], self._w_out_t)
            base = None
            off = g[:, :2].view(k, n, 2)
            if states.frame is not None:
                off = self._frame_ops(states.frame).rotate(off, self._frame_ops(states.frame).to_world)
            if states.base is None:
                mu = off + states.p0
            else:
                base = states.base + states.vel
                mu = off + base
            sigma = g[:, 2:4].clamp(self._ls_lo, self._ls_hi).exp_()
            rho = torch.tanh(g[:, 4]).mul_(RHO_MAX)
            if states.frame is not None:
                sigma, rho = self._frame_ops(states.frame).gaussian_to_world(sigma, rho, k)
            zeros = self._zeros.get(k * n)
            if zeros is None:
                zeros = self._zeros[k * n] = torch.zeros(k * n, 2)
            new = RNNStates(h=h, c=c, agent_in=zeros, pos=mu, p0=states.p0, bias=states.bias, base=base, vel=states.vel,
                            frame=states.frame)
            g = Gaussians(mu=mu.numpy().copy(), sigma=sigma.view(k, n, 2).numpy(), rho=rho.view(k, n).numpy())
        return new, g

    def rollout(self, obs: Observation, robot_path: np.ndarray) -> list[Gaussians]:
        """Predictions along one robot path (T+1, 2) starting at the robot's current position (K = 1)."""
        states = self.root(obs)
        out = []
        for t in range(len(robot_path) - 1):
            states, g = self.step(states, robot_path[t : t + 1], robot_path[t + 1 : t + 2])
            out.append(g)
        return out
