"""State evaluation functions (SEF1, SEF2) of the MCTS planner, and their normalisation to rewards.

For a node with robot position R, goal G and predicted agent Gaussians (mean X_i, covariance Sigma_i):

    SEF1 = w_goal * |R - G|^2 + w_social * sum_i alpha_i * U_i
    SEF2 = w_goal * |R - G|^2 + w_social * sum_i alpha_i * U_i * (1 + w_accel |accel_i|)

(w_accel: ``accel_weight`` of :func:`evaluate`, the planner option ``sef2_accel_weight``; 1, the paper's)

* ``alpha_i = 1 / gap_i`` when ``gap_i <= d`` (default 2 m) else 0, with ``gap_i`` the distance between
  footprints: the robot's body vs the agent's discs (pedestrians: one disc of ``PED_RADIUS``;
  vehicles: their rectangle, exactly). ``gap`` is floored at ``min_gap`` so
  alpha stays finite.
* ``U_i = sqrt(det Sigma_i)`` (:meth:`Gaussians.det_sqrt`).
* ``accel_i`` (m/s^2): change of the agent's implied velocity, (X_i - X_i_prev) / dt against its
  previous velocity (the observed one at the root).
* A predicted overlap (gap < 0 with the mean position) adds ``w_overlap`` per overlapping agent.

Rewards (:class:`RewardScale`): UCT's exploration constant c = sqrt(2)/2 assumes values in [0, 1], so
cost is turned into ``x = (w_goal * |R0 - G|^2 - cost) / S_k``, ``reward = 0.5 + 0.5 * min(x, 1)`` for x >= 0
and ``0.5 * exp(x)`` below (costs larger than any progress still keep their order instead of all
clipping to 0; only overlaps score exactly 0): relative to
the root's goal cost, divided by ``S_k`` = the largest reduction of the goal term the robot could achieve
in k = depth steps (full acceleration straight at the goal, floored near the goal). A node that makes
the best possible progress with nobody around scores 1, one that stays put 0.5, overlaps score 0. The
per-depth scale keeps shallow and deep nodes comparable, and values in [0, 1] make the temporary visit
increments of parallel selection act as a (pessimistic) virtual loss.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.safety.footprint import box_box_clearance, point_box_distance, robot_point_distance, rotate_into
from planner.types import DISC, PED_RADIUS, VEHICLE, ActionSet, Gaussians, RobotSpec

SEFS = ("sef1", "sef2")


class NodeTerm:
    """A named, weighted term of a node's cost beyond the state evaluation (as HighwayEnv names and weighs
    its rewards): the gap acceptance (``"gap"``, :mod:`planner.road.gap_cost`), keeping to the route
    (``"route"``, :mod:`planner.road.route_cost`) and the stop line (``"junction"``, :mod:`planner.road.junction_gap`).
    The search adds every present term's :meth:`cost` to the new nodes' cost, in that order."""

    name: str = ""
    weight: float = 0.0

    def cost(self, states: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """(K,) the weighted cost of K robot states ``(K, 4)`` at tree depths ``depth`` (K,)."""
        raise NotImplementedError


@dataclass(frozen=True)
class CostWeights:
    goal: float = 1.0
    social: float = 1.0
    overlap: float = 1000.0
    d: float = 2.0
    """Social radius (m) between footprints within which an agent contributes."""
    min_gap: float = 0.05
    """Floor (m) of the footprint gap in alpha = 1 / gap."""
    sigma_floor: tuple[float, float] | None = None
    """Optional floor (a, b) on each predicted sigma at tree depth k: U_i >= (a + b k)^2. Not in the
    paper: a confident learnt model (sigma ~0.03 m) makes proximity almost free under SEF1, while the
    constant-velocity predictor's schedule is (0.1, 0.05) (docs/predictor.md). None: the paper's U."""


@dataclass(frozen=True)
class AgentDiscs:
    """Agents' footprints: pedestrians as discs (offsets (N, 1, 2) from the agent's centre, radii (N, 1)),
    vehicles as oriented rectangles (``veh`` (N,) mask, ``half`` (N, 2) half extents, ``heading`` (N,),
    held at the observed heading), whose gaps :func:`footprint_gaps` computes exactly.
    ``centred``: no vehicles (the fast path)."""

    offsets: np.ndarray
    radii: np.ndarray
    centred: bool = False
    veh: np.ndarray | None = None
    half: np.ndarray | None = None
    heading: np.ndarray | None = None

    @classmethod
    def from_agents(cls, kind: np.ndarray, size: np.ndarray, heading: np.ndarray) -> "AgentDiscs":
        n = len(kind)
        kind = np.asarray(kind)
        size = np.asarray(size, dtype=float).reshape(n, 2)
        heading = np.nan_to_num(np.asarray(heading, dtype=float).reshape(n))
        veh = kind == VEHICLE
        base = (np.zeros((n, 1, 2)), np.full((n, 1), PED_RADIUS))
        if not veh.any():
            return cls(*base, centred=True)
        return cls(*base, centred=False, veh=veh, half=size / 2.0, heading=heading)


def footprint_gaps(robot: np.ndarray, agent_mu: np.ndarray, discs: AgentDiscs, spec: RobotSpec) -> np.ndarray:
    """Gap (m) between the robot's body and each agent's footprint; (K, 4), (K, N, 2) -> (K, N)."""
    k, n = agent_mu.shape[:2]
    if n == 0:
        return np.zeros((k, 0))
    gaps = robot_point_distance(robot, agent_mu, spec) - discs.radii[None, :, 0]
    if discs.centred:
        return gaps
    v = np.nonzero(discs.veh)[0]
    c2 = agent_mu[:, v]  # (K, V, 2)
    h2 = np.broadcast_to(discs.heading[v], c2.shape[:2])
    half2 = np.broadcast_to(discs.half[v], c2.shape)
    if spec.shape == DISC:
        local = rotate_into(robot[:, None, :2], c2, h2)
        gaps[:, v] = point_box_distance(local, half2) - spec.length / 2.0
    else:
        c1 = np.broadcast_to(robot[:, None, :2], c2.shape)
        h1 = np.broadcast_to(robot[:, None, 2], c2.shape[:2])
        gaps[:, v] = box_box_clearance(c1, h1, np.array([spec.length / 2.0, spec.width / 2.0]), c2, h2, half2)
    return gaps


@dataclass(frozen=True)
class Evaluation:
    cost: np.ndarray  # (K,)
    goal_term: np.ndarray  # (K,)
    social_term: np.ndarray  # (K,)
    overlap: np.ndarray  # (K,) bool: some agent overlaps the robot
    agent_vel: np.ndarray  # (K, N, 2) implied agent velocity over the step


def evaluate(
    robot: np.ndarray,
    goal: np.ndarray,
    gauss: Gaussians,
    prev_mu: np.ndarray,
    prev_vel: np.ndarray,
    discs: AgentDiscs,
    spec: RobotSpec,
    weights: CostWeights = CostWeights(),
    sef: str = "sef1",
    depth: np.ndarray | None = None,
    accel_weight: float = 1.0,
) -> Evaluation:
    """Cost of K nodes. robot (K, 4) after the step; prev_mu / prev_vel (K, N, 2) at the parent;
    depth (K,) of the new nodes (needed only with ``weights.sigma_floor``); ``accel_weight``: SEF2's
    weight on the predicted acceleration (ignored by SEF1)."""
    if sef not in SEFS:
        raise ValueError(f"unknown state evaluation function {sef!r}; valid: {', '.join(SEFS)}")
    d = robot[:, :2] - np.asarray(goal)[None, :2]
    goal_term = weights.goal * (d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])
    mu = gauss.mu
    vel = (mu - prev_mu) / spec.dt
    if mu.shape[1] == 0:
        z = np.zeros(len(robot))
        return Evaluation(goal_term, goal_term, z, z.astype(bool), vel)
    gaps = footprint_gaps(robot, mu, discs, spec)
    u = gauss.det_sqrt()
    if weights.sigma_floor is not None:
        if depth is None:
            raise ValueError("CostWeights.sigma_floor needs the nodes' depth")
        a, b = weights.sigma_floor
        u = np.maximum(u, ((a + b * np.asarray(depth, dtype=float)) ** 2)[:, None])
    term = np.where(gaps <= weights.d, u / np.maximum(gaps, weights.min_gap), 0.0)  # alpha * U
    if sef == "sef2":
        accel = np.linalg.norm(vel - prev_vel, axis=-1) / spec.dt
        term = term * (1.0 + accel_weight * accel)
    social = weights.social * term.sum(axis=1)
    n_overlap = np.count_nonzero(gaps < 0.0, axis=1)
    cost = goal_term + social + weights.overlap * n_overlap
    return Evaluation(cost, goal_term, social, n_overlap > 0, vel)


class RewardScale:
    """Maps costs of nodes at depth k to rewards in [0, 1] relative to the root (see module doc)."""

    def __init__(self, root_goal_cost: float, scale_by_depth: np.ndarray):
        self.root_goal_cost = float(root_goal_cost)
        self.scale = np.asarray(scale_by_depth, dtype=float)

    @classmethod
    def from_root(
        cls,
        robot: np.ndarray,
        goal: np.ndarray,
        spec: RobotSpec,
        action_set: ActionSet,
        max_depth: int,
        weights: CostWeights = CostWeights(),
    ) -> "RewardScale":
        d0 = float(np.hypot(robot[0] - goal[0], robot[1] - goal[1]))
        a_max = max(max(action_set.accels), 0.0)
        j = np.arange(1, max_depth + 1)
        speeds = np.minimum(robot[3] + j * a_max, spec.v_max)
        reach = np.concatenate([[0.0], np.cumsum(speeds * spec.dt)])  # (D+1,)
        best = np.maximum(d0 - reach, 0.0)
        gain = d0**2 - best**2
        floor = np.maximum(reach, spec.v_max * spec.dt) ** 2 * 0.25 + 1e-3
        scale = weights.goal * np.maximum(gain, floor)
        return cls(weights.goal * d0**2, scale)

    def reward(self, cost: np.ndarray, depth: np.ndarray) -> np.ndarray:
        s = self.scale[np.minimum(depth, len(self.scale) - 1)]
        x = (self.root_goal_cost - cost) / s
        return np.where(x >= 0.0, 0.5 + 0.5 * np.minimum(x, 1.0), 0.5 * np.exp(np.minimum(x, 0.0)))
