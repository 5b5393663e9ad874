"""Value learning for SARL (CrowdNav's ``ReplayMemory``, ``Trainer`` and value targets), in torch.

:class:`ReplayMemory` holds (joint state, value) pairs in preallocated tensors, padded to the most
humans seen with a mask, so one batch mixes scenes with different numbers of humans (the network leaves
padding out: :class:`~planner.sarl.network.ValueNetwork`). Oldest pairs are overwritten when full.

Targets (``gamma_bar = gamma ** (dt * v_pref)``): imitation learning uses each state's discounted return
``sum_t gamma_bar ** (t - i) * r_t``; reinforcement learning ``r_i + gamma_bar * V_target(s_{i+1})``, or
``r_i`` for the last state of an episode (CrowdNav's ``update_memory``).

:class:`Trainer`: SGD with momentum 0.9 on the mean squared error, batches of 100, as CrowdNav.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from planner.sarl.encoding import JOINT_DIM


def discounted_returns(rewards, gamma_bar: float) -> np.ndarray:
    """(T,) ``sum_{t >= i} gamma_bar ** (t - i) * r_t`` for every i."""
    out = np.zeros(len(rewards))
    acc = 0.0
    for i in range(len(rewards) - 1, -1, -1):
        acc = float(rewards[i]) + gamma_bar * acc
        out[i] = acc
    return out


def pad(states: list[np.ndarray], width: int | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """A list of (N_i, 13) joint states -> (B, W, 13) zero-padded tensor and (B, W) mask."""
    w = width or max(len(s) for s in states)
    x = torch.zeros((len(states), w, JOINT_DIM))
    m = torch.zeros((len(states), w), dtype=torch.bool)
    for i, s in enumerate(states):
        x[i, : len(s)] = torch.from_numpy(np.asarray(s, dtype=np.float32))
        m[i, : len(s)] = True
    return x, m


def td_targets(target_net: nn.Module, states: list[np.ndarray], rewards, gamma_bar: float) -> np.ndarray:
    """(T,) ``r_i + gamma_bar * V_target(s_{i+1})``, ``r_{T-1}`` for the last state."""
    rewards = np.asarray(rewards, dtype=float)
    out = rewards.copy()
    if len(states) > 1:
        x, m = pad(states[1:])
        with torch.no_grad():
            out[:-1] += gamma_bar * target_net(x, m)[:, 0].numpy()
    return out


class ReplayMemory:
    def __init__(self, capacity: int = 100_000, width: int = 12):
        self.capacity = int(capacity)
        self.states = torch.zeros((self.capacity, width, JOINT_DIM))
        self.mask = torch.zeros((self.capacity, width), dtype=torch.bool)
        self.values = torch.zeros((self.capacity, 1))
        self.position = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    @property
    def width(self) -> int:
        return self.states.shape[1]

    def _grow(self, width: int) -> None:
        extra = width - self.width
        self.states = torch.cat([self.states, torch.zeros((self.capacity, extra, JOINT_DIM))], dim=1)
        self.mask = torch.cat([self.mask, torch.zeros((self.capacity, extra), dtype=torch.bool)], dim=1)

    def push_episode(self, states: list[np.ndarray], values) -> None:
        if len(states) != len(values):
            raise ValueError("one value per state")
        widest = max((len(s) for s in states), default=0)
        if widest > self.width:
            self._grow(widest)
        for s, v in zip(states, values):
            i = self.position
            n = len(s)
            self.states[i].zero_()
            self.states[i, :n] = torch.from_numpy(np.asarray(s, dtype=np.float32))
            self.mask[i] = False
            self.mask[i, :n] = True
            self.values[i, 0] = float(v)
            self.position = (i + 1) % self.capacity
            self.size = min(self.size + 1, self.capacity)

    def batch(self, idx: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(states, mask, values) of rows ``idx``, trimmed to the widest scene among them."""
        m = self.mask[idx]
        w = max(int(m.sum(dim=1).max()), 1)
        return self.states[idx, :w], m[:, :w], self.values[idx]

    def state_dict(self) -> dict:
        n = self.size
        return {"states": self.states[:n].clone(), "mask": self.mask[:n].clone(), "values": self.values[:n].clone(),
                "position": int(self.position), "capacity": int(self.capacity)}

    def load_state_dict(self, d: dict) -> None:
        self.__init__(int(d["capacity"]), int(d["states"].shape[1]) if len(d["states"]) else self.width)
        n = len(d["values"])
        self.states[:n], self.mask[:n], self.values[:n] = d["states"], d["mask"], d["values"]
        self.size, self.position = n, int(d["position"])


class Trainer:
    """Regresses the network on the memory (``optimize_epoch``: every pair once per epoch, shuffled;
    ``optimize_batch``: random batches). ``generator`` seeds the sampling."""

    def __init__(self, network: nn.Module, memory: ReplayMemory, batch_size: int = 100, lr: float = 0.01,
                 generator: torch.Generator | None = None):
        self.network, self.memory, self.batch_size = network, memory, int(batch_size)
        self.criterion = nn.MSELoss()
        self.generator = generator or torch.Generator().manual_seed(0)
        self.set_learning_rate(lr)

    def set_learning_rate(self, lr: float) -> None:
        self.lr = float(lr)
        self.optimizer = torch.optim.SGD(self.network.parameters(), lr=self.lr, momentum=0.9)

    def _step(self, idx: torch.Tensor) -> float:
        x, m, v = self.memory.batch(idx)
        self.optimizer.zero_grad()
        loss = self.criterion(self.network(x, m), v)
        loss.backward()
        self.optimizer.step()
        return float(loss.detach())

    def optimize_epoch(self, epochs: int = 1) -> float:
        n = len(self.memory)
        if n == 0:
            raise ValueError("the replay memory is empty")
        self.network.train()
        mean = float("nan")
        for _ in range(int(epochs)):
            order = torch.randperm(n, generator=self.generator)
            losses = [self._step(order[i : i + self.batch_size]) for i in range(0, n, self.batch_size)]
            mean = float(np.mean(losses))
        self.network.eval()
        return mean

    def optimize_batch(self, batches: int) -> float:
        n = len(self.memory)
        if n == 0:
            raise ValueError("the replay memory is empty")
        self.network.train()
        losses = [self._step(torch.randint(n, (min(self.batch_size, n),), generator=self.generator))
                  for _ in range(int(batches))]
        self.network.eval()
        return float(np.mean(losses))
