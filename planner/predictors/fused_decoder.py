"""The response RNN's decoder step as a few large matrix products over preallocated buffers.

Same maths as :meth:`ResponseRNN.decode_step` + :func:`gaussian_params` (the reference, used in
training), rearranged for speed at one torch thread:

* each LSTM layer's gate pre-activations are ONE product ``[x, 1, h] @ W`` with
  ``W = [W_ih | b_ih + b_hh | W_hh]^T`` (the bias rides on a constant-1 input column, which is cheaper
  than a separate bias add); its input is a contiguous column range of one row buffer, laid out so
  that every layer reads its input in place and writes its new ``h`` where the next layer reads it;
* the tanh of the ``g`` gate is taken as ``2 sigmoid(2x) - 1`` (its weight columns are doubled), so one
  sigmoid over all four gates is the only wide transcendental pass per layer;
* the matrix products run in ``float32`` or ``bfloat16`` (``precision``); the cell state, the gate
  arithmetic and the Gaussian head stay in float32 either way;
* the embedding folds the robot input's normalisation and the per-agent ``kind`` input into one tiny
  product, and the head folds the output scale (as before).

Row layouts (one row per sequence, i.e. per (node, agent)):

* hidden rows, compute dtype: ``[e (embed) | 1 | h_0 | 1 | h_1 | ... | 1 | h_{L-1}]``; columns from
  ``embed`` on are the recurrent state (:attr:`Layout.state`), ones included, as the pool stores them;
* cell rows, float32: ``[c_0 | ... | c_{L-1} | agent_in (2) | robot (2, robot models) | kind (1,
  use_kind models) | 1 | pos (2) | base (2, residual_cv models)]``; ``agent_in .. 1`` is the embedding's
  input, ``pos`` the agent's latest predicted mean (world frame), ``base`` its constant-velocity
  position at the node's depth.

A model config change that adds decoder inputs must extend :class:`Layout` and
:meth:`FusedDecoder.step` the way ``decode_step`` builds them; ``tests/planner/test_fused_decoder.py``
compares the two for every config it lists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from planner.predictors.response_rnn import LOG_SIGMA_MAX, LOG_SIGMA_MIN, RHO_MAX, ModelConfig, ResponseRNN


@dataclass(frozen=True)
class Layout:
    """Column layout of the hidden and cell rows for one model config (see the module doc)."""

    layers: int
    hidden: int
    embed: int
    robot: bool
    kind: bool
    residual: bool

    @classmethod
    def of(cls, cfg: ModelConfig) -> "Layout":
        return cls(int(cfg.layers), int(cfg.hidden), int(cfg.embed), cfg.uses_robot, bool(cfg.use_kind), bool(cfg.residual_cv))

    # hidden rows ------------------------------------------------------------------------------
    @property
    def x_width(self) -> int:
        return self.embed + self.layers * (self.hidden + 1)

    @property
    def state(self) -> slice:
        """The recurrent part of a hidden row (what the pool stores)."""
        return slice(self.embed, self.x_width)

    @property
    def state_width(self) -> int:
        return self.layers * (self.hidden + 1)

    def one_cols(self) -> list[int]:
        """Constant-1 columns of a hidden row (the gate biases' inputs)."""
        return [self.embed + j * (self.hidden + 1) for j in range(self.layers)]

    def h_cols(self, layer: int) -> slice:
        start = self.embed + 1 + layer * (self.hidden + 1)
        return slice(start, start + self.hidden)

    def layer_in(self, layer: int) -> slice:
        """Layer 0 reads ``[e, 1, h_0]``, layer l ``[h_{l-1}, 1, h_l]``."""
        end = self.h_cols(layer).stop
        return slice(0 if layer == 0 else self.h_cols(layer - 1).start, end)

    # cell rows --------------------------------------------------------------------------------
    def c_cols(self, layer: int) -> slice:
        return slice(layer * self.hidden, (layer + 1) * self.hidden)

    @property
    def agent_in(self) -> slice:
        a = self.layers * self.hidden
        return slice(a, a + 2)

    @property
    def robot_cols(self) -> slice | None:
        a = self.agent_in.stop
        return slice(a, a + 2) if self.robot else None

    @property
    def kind_col(self) -> int | None:
        return self.agent_in.stop + 2 * self.robot if self.kind else None

    @property
    def one_col(self) -> int:
        return self.agent_in.stop + 2 * self.robot + int(self.kind)

    @property
    def emb_in(self) -> slice:
        return slice(self.agent_in.start, self.one_col + 1)

    @property
    def pos(self) -> slice:
        return slice(self.one_col + 1, self.one_col + 3)

    @property
    def base(self) -> slice | None:
        return slice(self.one_col + 3, self.one_col + 5) if self.residual else None

    @property
    def c_width(self) -> int:
        return self.one_col + 3 + 2 * self.residual


class _Views:
    """Per batch size B: every view of a workspace the step touches (built once, reused)."""

    def __init__(self, ws: "Workspace", b: int):
        lay = ws.layout
        h = lay.hidden
        x, c = ws.x[:b], ws.c[:b]
        self.x_state, self.c_all = x[:, lay.state], c
        self.emb_in, self.emb_out, self.e = c[:, lay.emb_in], ws.e_pre[:b], x[:, : lay.embed]
        self.z, self.s = ws.z[:b], ws.s[:b]
        self.cn, self.h32 = ws.cn[:b], ws.h32[:b]
        s = self.s
        self.i, self.f, self.g, self.o = s[:, :h], s[:, h : 2 * h], s[:, 2 * h : 3 * h], s[:, 3 * h :]
        self.layer_in = [x[:, lay.layer_in(j)] for j in range(lay.layers)]
        self.c = [c[:, lay.c_cols(j)] for j in range(lay.layers)]
        self.h = [x[:, lay.h_cols(j)] for j in range(lay.layers)]
        self.head_t = ws.head_t[:, :b]  # (5, B): one contiguous row per output
        self.h32_t = self.h32.t()
        self.agent_in = c[:, lay.agent_in]
        self.pos = c[:, lay.pos]
        self.robot = None if lay.robot_cols is None else c[:, lay.robot_cols]
        self.base = None if lay.base is None else c[:, lay.base]


class Workspace:
    """Preallocated buffers for batches of up to ``rows`` sequences (grown on demand, never shrunk).

    ``version`` counts the writes into it (a pool read, a step): states that live in a workspace are
    valid only at the version they were made at (see ``RNNStates``)."""

    def __init__(self, decoder: "FusedDecoder", rows: int = 0):
        self.decoder = decoder
        self.layout = decoder.layout
        self.rows = 0
        self.version = 0
        self._views: dict[int, _Views] = {}
        self.ensure(max(int(rows), 1))

    def ensure(self, rows: int) -> None:
        if rows <= self.rows:
            return
        r = max(int(rows), 2 * self.rows)
        lay, dt = self.layout, self.decoder.dtype
        g4 = 4 * lay.hidden
        old = (self.x, self.c) if self.rows else None
        self.x = torch.zeros(r, lay.x_width, dtype=dt)
        self.c = torch.zeros(r, lay.c_width)
        if old is not None:  # keep what the rows held (a grow between a read and its step)
            self.x[: self.rows].copy_(old[0])
            self.c[: self.rows].copy_(old[1])
        self.z = torch.zeros(r, g4, dtype=dt)
        self.s = self.z if dt == torch.float32 else torch.zeros(r, g4)
        self.e_pre = torch.zeros(r, lay.embed)
        self.cn = torch.zeros(r, lay.hidden)
        self.h32 = torch.zeros(r, lay.hidden)
        self.head_t = torch.zeros(5, r)
        self.rows = r
        self._views.clear()

    def views(self, b: int) -> _Views:
        v = self._views.get(b)
        if v is None:
            if len(self._views) >= 64:  # many distinct batch sizes over time: keep the dict small
                self._views.clear()
            v = self._views[b] = _Views(self, b)
        return v


class FusedDecoder:
    """The fused weights of one :class:`ResponseRNN` decoder + head, in one compute dtype."""

    def __init__(self, model: ResponseRNN, dtype: torch.dtype = torch.float32):
        if dtype not in (torch.float32, torch.bfloat16):
            raise ValueError(f"dtype must be float32 or bfloat16, got {dtype}")
        cfg = model.config
        self.config, self.dtype, self.layout = cfg, dtype, Layout.of(cfg)
        lay = self.layout
        with torch.no_grad():
            self.w_emb = self._embedding(model)
            self.w_layers = [self._layer(model.decoder, j).to(dtype).contiguous() for j in range(lay.layers)]
            scale = float(model.target_std)
            hw, hb = model.head.weight.detach().clone().float(), model.head.bias.detach().clone().float()
            hw[:2] *= scale
            hb[:2] *= scale
            hb[2:4] += math.log(scale)
            self.w_head, self.b_head = hw.contiguous(), hb[:, None].contiguous()
        self.ls_lo, self.ls_hi = LOG_SIGMA_MIN + math.log(scale), LOG_SIGMA_MAX + math.log(scale)

    def _embedding(self, model: ResponseRNN) -> torch.Tensor:
        """(inputs + 1, embed) float32: ``[agent_in, robot (raw), kind, 1] @ w`` = the embedding's
        pre-activation of ``decode_step`` (robot input normalisation folded in)."""
        lin = model.embed[0]
        w, b = lin.weight.detach().clone().float(), lin.bias.detach().clone().float()
        if self.config.uses_robot:
            std, mean = model.in_std[2:4].float(), model.in_mean[2:4].float()
            b -= (w[:, 2:4] * (mean / std)).sum(1)
            w[:, 2:4] /= std
        return torch.cat([w.t(), b[None]], 0).contiguous()

    def _layer(self, lstm: torch.nn.LSTM, j: int) -> torch.Tensor:
        """(in + 1 + hidden, 4 hidden) float32 ``[W_ih | b | W_hh]^T``, g-gate columns doubled."""
        h = self.layout.hidden
        w_ih, w_hh = getattr(lstm, f"weight_ih_l{j}").float(), getattr(lstm, f"weight_hh_l{j}").float()
        b = torch.zeros(4 * h)
        for name in (f"bias_ih_l{j}", f"bias_hh_l{j}"):
            if getattr(lstm, name, None) is not None:
                b = b + getattr(lstm, name).float()
        w = torch.cat([w_ih.t(), b[None], w_hh.t()], 0).clone()
        w[:, 2 * h : 3 * h] *= 2.0  # tanh(x) = 2 sigmoid(2x) - 1
        return w

    def workspace(self, rows: int = 0) -> Workspace:
        return Workspace(self, rows)

    # ----------------------------------------------------------------- the step
    def step(self, ws: Workspace, k: int, n: int, robot: torch.Tensor | None, p0: torch.Tensor, vel: torch.Tensor | None):
        """Advance the first ``k * n`` rows of ``ws`` one decoder step, in place.

        robot: (k, 1, 2) world-frame robot input position per node (None: no-robot model); p0 (n, 2)
        the agents' root positions; vel (n, 2) their last displacement (residual_cv models).
        Returns (mu (k, n, 2), sigma (k, n, 2), rho (k, n)), fresh contiguous float64 arrays."""
        b = k * n
        v = ws.views(b)
        pos = v.pos.view(k, n, 2)
        if v.robot is not None:  # robot input r - mu_prev, world frame (normalised by w_emb)
            torch.sub(robot, pos, out=v.robot.view(k, n, 2))
        torch.mm(v.emb_in, self.w_emb, out=v.emb_out)
        if self.dtype != torch.float32:  # ReLU, then cast into the row
            v.e.copy_(v.emb_out.relu_())
        else:
            torch.clamp(v.emb_out, min=0.0, out=v.e)
        v.agent_in.zero_()  # zero-feed after the first step
        s, cn, h32, bf16 = v.s, v.cn, v.h32, self.dtype != torch.float32
        for j, w in enumerate(self.w_layers):
            torch.mm(v.layer_in[j], w, out=v.z)
            if bf16:
                s.copy_(v.z)
            s.sigmoid_()
            c = v.c[j]
            torch.mul(v.f, c, out=cn)  # c' = f c + i (2 s_g - 1)
            cn.sub_(v.i)
            cn.addcmul_(v.i, v.g, value=2.0)
            c.copy_(cn)
            torch.mul(v.o, cn.tanh_(), out=h32)  # h' = o tanh(c'), float32 (the head reads the last)
            v.h[j].copy_(h32)
        g = torch.addmm(self.b_head, self.w_head, v.h32_t, out=v.head_t)  # (5, B), float32
        g[2:4].clamp_(self.ls_lo, self.ls_hi).exp_()
        g[4].tanh_().mul_(RHO_MAX)
        if v.base is not None:  # residual on the constant-velocity position at this depth
            base = v.base.view(k, n, 2)
            base += vel
            torch.add(g[:2].t().view(k, n, 2), base, out=pos)
        else:
            torch.add(g[:2].t().view(k, n, 2), p0, out=pos)
        out = torch.empty(5 * b, dtype=torch.float64)  # mu | sigma | rho, each contiguous
        mu, sigma, rho = out[: 2 * b].view(k, n, 2), out[2 * b : 4 * b].view(k, n, 2), out[4 * b :].view(k, n)
        mu.copy_(pos)
        sigma.copy_(g[2:4].t().view(k, n, 2))
        rho.copy_(g[4].view(k, n))
        return mu.numpy(), sigma.numpy(), rho.numpy()
