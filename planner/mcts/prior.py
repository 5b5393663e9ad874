"""The order in which a node's untried actions are expanded: goal-directed first.

The paper expands a random untried action. With 25 actions, progressive widening and a few hundred
nodes per decision, which children exist decides the tree, so random order makes consecutive decisions
disagree (the robot weaves). Here each node's actions are ranked by their distance, in the action grid
``(i_accel, i_yaw)``, from the action a plain go-to-goal controller would take there (the yaw closest to
the heading error, the speed change closest to a target speed that brakes in time for the goal and
slows while turning, as :class:`planner.baselines.straight.StraightPlanner` does), ties broken at
random. The search still explores every action as visits grow; the prior only says what to try first.
"""

from __future__ import annotations

import numpy as np

from planner.kinematics import wrap_angle
from planner.types import ActionSet, RobotSpec


class GoalPrior:
    """Expansion keys (lower = expand first) for K nodes, vectorised."""

    def __init__(self, action_set: ActionSet, spec: RobotSpec, goal_tolerance: float = 0.5):
        self.accels = np.asarray(action_set.accels, dtype=float)
        self.yaws = np.asarray(action_set.yaws, dtype=float)
        na, ny = len(self.accels), len(self.yaws)
        ia, iy = np.meshgrid(np.arange(na), np.arange(ny), indexing="ij")
        self._ia, self._iy = ia.ravel(), iy.ravel()  # (A,) grid coordinates of each action index
        self.spec = spec
        self.decel = max(-float(self.accels.min()), 1e-6) / spec.dt  # m/s^2
        self.goal_tolerance = float(goal_tolerance)

    def nominal(self, robot: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(K,) accel and yaw grid indices of the go-to-goal action at each state."""
        dx, dy = goal[0] - robot[:, 0], goal[1] - robot[:, 1]
        err = wrap_angle(np.arctan2(dy, dx) - robot[:, 2])
        iy = np.argmin(np.abs(self.yaws[None, :] - err[:, None]), axis=1)
        dist = np.hypot(dx, dy)
        v = np.minimum(self.spec.v_max, np.sqrt(2.0 * self.decel * np.maximum(dist - 0.5 * self.goal_tolerance, 0.0)))
        v = v * np.maximum(np.cos(err), 0.0) ** 2
        ia = np.argmin(np.abs(self.accels[None, :] - (v - robot[:, 3])[:, None]), axis=1)
        return ia, iy

    def keys(self, robot: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """(K, A) ranks: grid distance from the nominal action plus a random tie-break in [0, 0.5)."""
        ia, iy = self.nominal(robot, goal)
        d = np.abs(self._ia[None, :] - ia[:, None]) + np.abs(self._iy[None, :] - iy[:, None])
        return d + 0.5 * rng.random(d.shape)
