"""Look-ahead beyond the search tree: short constant-velocity roll-outs of the robot against the agents.

Two questions are asked of K robot states at once, with every agent continued at constant velocity and
the clearance shrunk by a margin that grows with the look-ahead time, ``margin0 + margin_rate * t``:

* :meth:`BrakingCheck.fault_gap`, *passive safety*: braking from the state (the strongest deceleration of
  the action set, heading held, until the robot stands, then ``hold_steps`` more steps standing), does the
  robot keep clear of everyone it drives towards? A (step, agent) pair counts while the robot moves
  towards that agent faster than ``v_fault``, and always for vehicles crossing the robot's heading
  (stopping in a crossing car's path is not safe); a pedestrian walking into a standing robot does not make the state unsafe (the proximity and
  time-to-collision costs still score it). Negative: unsafe. This is the "inevitable collision state"
  test of the MCTS nodes and the test of :class:`planner.safety.filter.SafetyFilter`, so both agree.
* :meth:`BrakingCheck.time_to_collision`: driving on at the state's speed and heading, how long until the
  robot touches anyone (any agent, any fault), capped at ``ttc_horizon``.
* :meth:`BrakingCheck.sweep_gap`: the step of an action itself, from the robot's pose to the next one,
  through ``sweep_samples`` poses between them (heading and position interpolated), twice: with the
  agents held where they are, and with them walking on at constant velocity to the same instant. A
  (pose, agent) pair counts where the robot's own motion has brought the gap below what it would be with
  the robot held at its start pose (the reports' rule for "robot at fault", :mod:`sumo_crowd.episode.contact`),
  so a robot that turns on the spot, which the braking test sees standing, may not sweep its corner or
  side into someone beside it, nor into someone walking up to it.

Vectorised over K states x roll-out steps x N agents (one footprint computation per call).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.cost import AgentDiscs, footprint_gaps
from planner.types import VEHICLE, RobotSpec

CROSSING_COS = float(np.cos(np.deg2rad(30.0)))
"""A vehicle moving more than 30 degrees off the robot's heading line crosses its path."""


def _rollout_gaps(robot, travelled, times, agent_pos, agent_vel, discs, spec):
    """Gaps (K, S, N) of the robot moved ``travelled`` (K, S) metres along its heading at ``times`` (S,)
    against agents at constant velocity; also the agents' positions (K, S, N, 2)."""
    k, s = travelled.shape
    n = agent_pos.shape[1]
    c, sn = np.cos(robot[:, 2]), np.sin(robot[:, 2])
    pose = np.repeat(robot[:, None, :], s, axis=1).copy()  # (K, S, 4)
    pose[..., 0] += c[:, None] * travelled
    pose[..., 1] += sn[:, None] * travelled
    pos = agent_pos[:, None] + agent_vel[:, None] * times[None, :, None, None]  # (K, S, N, 2)
    gaps = footprint_gaps(pose.reshape(k * s, 4), pos.reshape(k * s, n, 2), discs, spec)
    return gaps.reshape(k, s, n), pose, pos


@dataclass(frozen=True)
class BrakingCheck:
    decel: float
    """Speed reduction per control step while braking (m/s per step, > 0): the action set's strongest."""
    margin0: float = 0.1
    """Clearance margin (m) at the start of the look-ahead."""
    margin_rate: float = 0.1
    """Growth of the margin (m per second of look-ahead)."""
    v_fault: float = 0.05
    """The robot is at fault while its velocity towards the agent exceeds this (m/s). Kept well below the
    0.2 m/s of the reports' "robot at fault" count: at 0.2 a robot could creep into a standing person."""
    hold_steps: int = 5
    """Steps checked after the robot has stopped (vehicles only: for pedestrians a standing robot is
    never at fault)."""
    ttc_horizon: float = 3.0
    """Time-to-collision look-ahead (s)."""
    ttc_samples: int = 8
    """Roll-out steps of the time-to-collision look-ahead (evenly spaced up to the horizon)."""
    sweep_samples: int = 2
    """Poses checked along an action's own step by :meth:`sweep_gap` (its end included)."""

    def __post_init__(self):
        if not self.decel > 0:
            raise ValueError(f"BrakingCheck.decel must be > 0, got {self.decel}")

    def steps(self, v_max: float) -> int:
        """Braking steps from ``v_max`` to standstill, plus the hold."""
        return max(1, int(math.ceil(v_max / self.decel - 1e-9))) + self.hold_steps

    def fault_gap(self, robot: np.ndarray, agent_pos: np.ndarray, agent_vel: np.ndarray, discs: AgentDiscs,
                  spec: RobotSpec, kind: np.ndarray | None = None) -> np.ndarray:
        """(K,) smallest margin-reduced gap over the braking manoeuvre among the (step, agent) pairs that
        count (see the module doc); +inf when none count. robot (K, 4); agent_pos, agent_vel (K, N, 2);
        kind (N,) agent kinds (None: all pedestrians). The manoeuvre starts at the state itself (t = 0)."""
        k, n = agent_pos.shape[:2]
        if n == 0 or k == 0:
            return np.full(k, np.inf)
        m = self.steps(spec.v_max)
        j = np.arange(m + 1, dtype=float)
        speed = np.maximum(robot[:, 3:4] - j[None, :] * self.decel, 0.0)  # (K, M+1) speed at step j
        travelled = np.concatenate([np.zeros((k, 1)), np.cumsum(speed[:, 1:] * spec.dt, axis=1)], axis=1)
        times = j * spec.dt
        veh = np.zeros(n, dtype=bool) if kind is None else np.asarray(kind) == VEHICLE
        if not veh.any():  # only pedestrians: steps at which nobody moves cannot count
            live = np.nonzero((speed > self.v_fault).any(axis=0))[0]
            if len(live) == 0:
                return np.full(k, np.inf)
            speed, travelled, times = speed[:, live], travelled[:, live], times[live]
        gaps, pose, pos = _rollout_gaps(robot, travelled, times, agent_pos, agent_vel, discs, spec)
        gaps = gaps - (self.margin0 + self.margin_rate * times)[None, :, None]
        d = pos - pose[:, :, None, :2]  # (K, S, N, 2)
        dist = np.maximum(np.hypot(d[..., 0], d[..., 1]), 1e-9)
        c, s = np.cos(robot[:, 2])[:, None, None], np.sin(robot[:, 2])[:, None, None]
        towards = speed[:, :, None] * (c * d[..., 0] + s * d[..., 1]) / dist
        # a vehicle counts even when the robot stands if it crosses the robot's heading (stopping in a
        # crossing car's path is not safe); one driving along it (a follower, or oncoming in its lane) is
        # left to the approach rule: SUMO's car-following brakes behind a robot on its lane
        vv = agent_vel  # (K, N, 2)
        vs = np.hypot(vv[..., 0], vv[..., 1])
        along = np.abs(c[:, :, 0] * vv[..., 0] + s[:, :, 0] * vv[..., 1]) / np.maximum(vs, 1e-9)
        crossing = veh[None, :] & (vs > 0.5) & (along < CROSSING_COS)  # (K, N)
        counts = (towards > self.v_fault) | crossing[:, None, :]
        return np.where(counts, gaps, np.inf).min(axis=(1, 2))

    def sweep_gap(self, robot: np.ndarray, nxt: np.ndarray, agent_pos: np.ndarray, discs: AgentDiscs,
                  spec: RobotSpec, agent_vel: np.ndarray | None = None) -> np.ndarray:
        """(A,) smallest ``margin0``-reduced gap along each action's own step from the pose ``robot`` (4,) to
        ``nxt`` (A, 4), agents (N, 2) held where they are and, given ``agent_vel`` (N, 2), also walking on
        at it, over the pairs whose gap the robot's motion has shrunk (see the module doc); +inf when none."""
        a, n = len(nxt), len(agent_pos)
        if n == 0 or a == 0:
            return np.full(a, np.inf)
        robot = np.asarray(robot, float)
        agent_pos = np.asarray(agent_pos, float)
        moves = [None]  # the agents held: the robot-kept-still gaps are the same at every sample
        if agent_vel is not None and np.any(agent_vel):
            moves.append(np.asarray(agent_vel, float) * spec.dt)
        start = footprint_gaps(robot[None], agent_pos[None], discs, spec)[0]
        turn = (nxt[:, 2] - robot[2] + np.pi) % (2.0 * np.pi) - np.pi
        out = np.full(a, np.inf)
        for f in np.arange(1, self.sweep_samples + 1) / self.sweep_samples:
            pose = np.array(nxt, dtype=float)
            pose[:, :2] = robot[None, :2] + f * (nxt[:, :2] - robot[None, :2])
            pose[:, 2] = robot[2] + f * turn
            for move in moves:
                pos = agent_pos if move is None else agent_pos + f * move
                # the gap with the robot kept still at its start pose
                held = start if move is None else footprint_gaps(robot[None], pos[None], discs, spec)[0]
                gaps = footprint_gaps(pose, np.broadcast_to(pos, (a, n, 2)), discs, spec)
                counted = np.where(gaps < held[None, :] - 1e-9, gaps - self.margin0, np.inf)
                out = np.minimum(out, counted.min(axis=1))
        return out

    def time_to_collision(self, robot: np.ndarray, agent_pos: np.ndarray, agent_vel: np.ndarray,
                          discs: AgentDiscs, spec: RobotSpec) -> np.ndarray:
        """(K,) seconds until the robot, driving on at its speed and heading, comes within the margin of an
        agent (0 when it already is); ``ttc_horizon`` when it does not within the horizon."""
        k, n = agent_pos.shape[:2]
        out = np.full(k, self.ttc_horizon)
        if n == 0 or k == 0:
            return out
        times = np.linspace(0.0, self.ttc_horizon, self.ttc_samples + 1)[1:]
        travelled = robot[:, 3:4] * times[None, :]
        gaps, _, _ = _rollout_gaps(robot, travelled, times, agent_pos, agent_vel, discs, spec)
        hit = (gaps - (self.margin0 + self.margin_rate * times)[None, :, None]).min(axis=2) < 0.0  # (K, S)
        first = np.where(hit.any(axis=1), np.argmax(hit, axis=1), -1)
        out[first >= 0] = times[first[first >= 0]] - times[0]  # the last sample known to be clear
        return out


def strongest_decel(accels) -> float:
    """The action set's largest speed reduction per step (> 0), or a ValueError."""
    d = -min(accels)
    if not d > 0:
        raise ValueError("the action set cannot brake (no negative speed change)")
    return float(d)
