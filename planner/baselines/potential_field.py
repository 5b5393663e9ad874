"""Reactive potential field: attraction to the goal, repulsion from agents, no look-ahead.

Force on the robot at R:

* attraction ``k_att * (G - R) / |G - R|`` (unit pull toward the goal);
* repulsion from every agent whose footprint gap g (robot rectangle vs agent discs, as in
  :mod:`planner.cost`) is below ``influence``: ``k_rep * (1/g - 1/influence) / g^2`` along the direction
  from the agent to the robot (gap floored at ``min_gap``).

The force's direction is the desired heading; the desired speed is ``v_max`` scaled down when the
robot faces away from it, when an agent is close (``g / slow_gap``) and near the goal (so it can stop
with the set's strongest deceleration). Both are mapped to the nearest action of the discrete
:class:`~planner.types.ActionSet`.
"""

from __future__ import annotations

import numpy as np

from planner.cost import AgentDiscs, footprint_gaps
from planner.kinematics import wrap_angle
from planner.types import Action, Observation, PlannerContext


class PotentialFieldPlanner:
    name = "potential-field"

    def __init__(
        self,
        k_att: float = 1.0,
        k_rep: float = 0.5,
        influence: float = 2.0,
        min_gap: float = 0.05,
        slow_gap: float = 1.0,
        min_speed: float = 0.0,
        **_ignored,
    ):
        # budget_ms / iterations / seed are meaningless here and accepted for a uniform interface
        if influence <= 0 or min_gap <= 0 or slow_gap <= 0:
            raise ValueError("influence, min_gap and slow_gap must be > 0")
        self.k_att, self.k_rep = float(k_att), float(k_rep)
        self.influence, self.min_gap, self.slow_gap = float(influence), float(min_gap), float(slow_gap)
        self.min_speed = float(min_speed)
        self.context = PlannerContext(goal=np.zeros(2))
        self.last_info: dict = {}

    def reset(self, context: PlannerContext, seed: int) -> None:
        self.context = context
        self.last_info = {}

    def force(self, obs: Observation) -> tuple[np.ndarray, float]:
        """(total force (2,), smallest footprint gap to any agent, inf when none)."""
        robot = np.asarray(obs.robot, dtype=float)
        to_goal = np.asarray(obs.goal, dtype=float)[:2] - robot[:2]
        dist = float(np.hypot(*to_goal))
        f = self.k_att * to_goal / max(dist, 1e-9)
        n = obs.n_agents
        if n == 0:
            return f, np.inf
        pos = np.nan_to_num(np.asarray(obs.agent_pos, dtype=float)).reshape(n, 2)
        discs = AgentDiscs.from_agents(obs.agent_kind, obs.agent_size, obs.agent_heading)
        gaps = footprint_gaps(robot[None], pos[None], discs, obs.robot_spec)[0]
        near = gaps < self.influence
        if near.any():
            g = np.maximum(gaps[near], self.min_gap)
            away = robot[None, :2] - pos[near]
            away /= np.maximum(np.linalg.norm(away, axis=1, keepdims=True), 1e-9)
            mag = self.k_rep * (1.0 / g - 1.0 / self.influence) / g**2
            f = f + (mag[:, None] * away).sum(axis=0)
        return f, float(gaps.min())

    def plan(self, obs: Observation) -> Action:
        ctx = self.context
        spec, actions = ctx.robot_spec, ctx.action_set
        robot = np.asarray(obs.robot, dtype=float)
        f, gap = self.force(obs)
        heading_err = float(wrap_angle(np.arctan2(f[1], f[0]) - robot[2]))
        dist = float(np.hypot(*(np.asarray(obs.goal, dtype=float)[:2] - robot[:2])))
        decel = abs(min(actions.accels)) / spec.dt
        v = min(spec.v_max, np.sqrt(2.0 * decel * max(dist - 0.5 * ctx.goal_tolerance, 0.0)))
        v *= max(np.cos(heading_err), 0.0) ** 2
        if np.isfinite(gap):
            v *= float(np.clip(gap / self.slow_gap, 0.0, 1.0))
        v = max(v, self.min_speed)
        action = actions.nearest(v - robot[3], heading_err)
        self.last_info = {"force": f.tolist(), "heading_error": heading_err, "target_speed": v, "min_gap": gap}
        return action
