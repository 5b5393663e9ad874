"""Training episodes for SARL through the normal Simulator seam: observe -> plan -> apply -> advance,
recording the joint state at each decision and the step's reward.

The outcome follows the episode loop's rules (``sumo_crowd.episode``): a collision (the world's own
``collision_message``, or our geometry on the new frame), success (the robot within the goal tolerance
after the step), timeout (the scenario's time limit). The reward of a step is SARL's
(:mod:`planner.sarl.reward`, ``segment`` rule: the closest approach along the step's relative motion,
humans at their velocity before the step, robot at its step velocity): -0.25 on a collision, +1 on
success, the discomfort penalty below 0.2 m. ``disagreements`` counts steps where the world's verdict and
the reward's collision test differ (0 in the ORCA world, whose check is the same rule; a test holds it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from planner.sarl.policy import disc_radii, observation_state
from planner.sarl.reward import COLLISION_PENALTY, SUCCESS_REWARD, discomfort_penalty, segment_gaps
from planner.types import ActionSet, PlannerContext
from sumo_crowd.observe import Observer
from sumo_crowd.safety import check_frame, maybe_close


@dataclass
class Rollout:
    seed: int
    outcome: str = "timeout"
    states: list = field(default_factory=list)
    """(N, 13) joint state at each decision (the observation before the action)."""
    rewards: list = field(default_factory=list)
    time_s: float = 0.0
    disagreements: int = 0

    def discounted_return(self, gamma_bar: float) -> float:
        return float(sum(r * gamma_bar**t for t, r in enumerate(self.rewards)))


def _step_velocity(robot_before: np.ndarray, robot_after: np.ndarray, dt: float) -> np.ndarray:
    return (np.asarray(robot_after[:2], dtype=float) - np.asarray(robot_before[:2], dtype=float)) / dt


def rollout(sim, spec, seed: int, policy, actions, *, max_steps: int | None = None) -> Rollout:
    """One episode of ``policy`` (any planner) in ``sim`` (started here; not closed), encoding states
    for a network with the action set ``actions`` (:class:`planner.sarl.actions.SARLActions`)."""
    frame = sim.start(spec, seed, with_robot=True, robot_mode="planner")
    robot_spec = sim.robot_spec
    goal = np.asarray(sim.goal, dtype=float)
    dt = float(robot_spec.dt)
    policy.reset(PlannerContext(goal=goal, robot_spec=robot_spec, action_set=getattr(sim, "action_set", ActionSet()),
                                goal_tolerance=spec.goal_tolerance), seed)
    observer = Observer(spec.sensing_radius)
    limit = math.ceil(spec.time_limit_s / dt - 1e-9)
    if max_steps is not None:
        limit = min(limit, int(max_steps))
    out = Rollout(int(seed))
    for _ in range(limit):
        obs = observer.observe(frame, goal, robot_spec)
        out.states.append(observation_state(obs, actions))
        sim.apply(policy.plan(obs))
        new = sim.advance()
        step_vel = _step_velocity(frame.robot, new.robot, dt)
        radius_sum = robot_spec.radius + disc_radii(frame.kind, frame.size)
        gaps = segment_gaps(frame.robot[:2], step_vel[None], frame.pos, frame.vel, radius_sum, dt)[0]
        dmin = float(gaps.min()) if len(gaps) else math.inf
        reached = bool(np.hypot(*(new.robot[:2] - goal)) <= spec.goal_tolerance)
        collided = bool(getattr(sim, "collision_message", None)) or (
            maybe_close(new, robot_spec) and check_frame(new, robot_spec).collision)
        out.disagreements += int(collided != (dmin < 0.0))
        frame = new
        if collided:
            out.rewards.append(COLLISION_PENALTY)
            out.outcome = "collision"
            break
        if reached:
            out.rewards.append(SUCCESS_REWARD)
            out.outcome = "success"
            break
        out.rewards.append(discomfort_penalty(max(dmin, 0.0), dt))
        if frame.t >= spec.time_limit_s - 1e-9:
            break
    out.time_s = float(frame.t)
    return out
