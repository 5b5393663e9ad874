"""SARL's immediate reward of one step, for every candidate action at once.

+1 on reaching the goal, -0.25 on a collision, ``(gap - 0.2) * 0.5 * dt`` when the closest robot-human gap
(centre distance minus both radii) is below the discomfort distance of 0.2 m, else 0; a collision
outranks reaching the goal, which outranks discomfort. Two rules for "collision", "gap" and "goal", as in
the authors' code:

``segment`` (the testbed's own step rule, what CrowdNav's ORCA look-ahead got back from the simulator):
    the gap is the closest distance along the step's relative motion (robot moving with the action,
    each human with its *current* velocity: point-to-segment); the goal is reached when the robot's
    position after the step is within ``goal_radius`` (the world's goal tolerance) of it.
``endpoint`` (CrowdNav's ``compute_reward``, used with the constant-velocity look-ahead): the gap is
    measured between the positions after the step; the goal counts within the robot's radius.
"""

from __future__ import annotations

import numpy as np

RULES = ("segment", "endpoint")
SUCCESS_REWARD = 1.0
COLLISION_PENALTY = -0.25
DISCOMFORT_DIST = 0.2
DISCOMFORT_FACTOR = 0.5


def segment_gaps(robot_pos, robot_step_vel, human_pos, human_vel, radius_sum, dt: float) -> np.ndarray:
    """(A, N) closest gaps during the step: robot at robot_pos (2,) moving with robot_step_vel (A, 2),
    humans at human_pos (N, 2) moving with human_vel (N, 2)."""
    p = np.asarray(human_pos, dtype=float)[None, :, :] - np.asarray(robot_pos, dtype=float)[None, None, :2]  # (1, N, 2)
    v = np.asarray(human_vel, dtype=float)[None, :, :] - np.asarray(robot_step_vel, dtype=float)[:, None, :]  # (A, N, 2)
    e = p + v * dt
    seg = e - p
    len2 = (seg**2).sum(axis=2)
    u = np.where(len2 > 0, -(p * seg).sum(axis=2) / np.where(len2 > 0, len2, 1.0), 0.0)
    u = np.clip(u, 0.0, 1.0)
    closest = p + u[..., None] * seg
    return np.hypot(closest[..., 0], closest[..., 1]) - radius_sum


def endpoint_gaps(robot_next, human_next, radius_sum) -> np.ndarray:
    """(A, N) gaps between the robot's next positions (A, 2) and the humans' (A, N, 2) or (N, 2)."""
    h = np.asarray(human_next, dtype=float)
    if h.ndim == 2:
        h = h[None]
    d = h - np.asarray(robot_next, dtype=float)[:, None, :2]
    return np.hypot(d[..., 0], d[..., 1]) - radius_sum


def discomfort_penalty(gap: float, dt: float) -> float:
    """The reward of a step whose closest gap is ``gap`` (no collision, goal not reached)."""
    return (gap - DISCOMFORT_DIST) * DISCOMFORT_FACTOR * dt if gap < DISCOMFORT_DIST else 0.0


def reward_from_gaps(gaps: np.ndarray, reached: np.ndarray, dt: float) -> np.ndarray:
    """(A,) rewards from (A, N) gaps and (A,) goal-reached flags."""
    a = len(reached)
    dmin = gaps.min(axis=1) if gaps.shape[1] else np.full(a, np.inf)
    r = np.where(dmin < DISCOMFORT_DIST, (dmin - DISCOMFORT_DIST) * DISCOMFORT_FACTOR * dt, 0.0)
    r = np.where(reached, SUCCESS_REWARD, r)
    return np.where(dmin < 0.0, COLLISION_PENALTY, r)


def step_rewards(rule: str, *, robot_pos, robot_step_vel, robot_next, goal, human_pos, human_vel, human_next,
                 robot_radius: float, human_radius, goal_radius: float, dt: float) -> np.ndarray:
    """(A,) rewards of A candidate actions under ``rule`` (see the module doc)."""
    radius_sum = float(robot_radius) + np.asarray(human_radius, dtype=float)
    robot_next = np.asarray(robot_next, dtype=float)
    to_goal = robot_next[:, :2] - np.asarray(goal, dtype=float)[None, :2]
    dist = np.hypot(to_goal[:, 0], to_goal[:, 1])
    if rule == "segment":
        gaps = segment_gaps(robot_pos, robot_step_vel, human_pos, human_vel, radius_sum, dt)
        return reward_from_gaps(gaps, dist < goal_radius, dt)
    if rule == "endpoint":
        gaps = endpoint_gaps(robot_next, human_next, radius_sum)
        return reward_from_gaps(gaps, dist < robot_radius, dt)
    raise ValueError(f"reward rule must be one of {', '.join(RULES)}, got {rule!r}")
