"""ORCA look-ahead on the planning side: the humans' next step as the paper's testbed computes it, from
the observation, with the same ORCA library (``pyrvo``, RVO2) the ORCA world steps.

The testbed's rule (CrowdNav's ORCA human policy): every human runs a one-step RVO2 simulation of itself
plus every other agent (the robot included when it is visible), all with radius ``radius + 0.01 +
safety_space`` (0.3 + 0.01 + 0.1 m); its own preferred velocity points at its goal (unit length, or the
full vector when closer than 1 m), the others' are zero. An agent's ORCA velocity depends only on its own
preferred velocity and the others' positions and current velocities, so one RVO2 step of all the agents,
each with its own preferred velocity, gives every human's velocity at once (the same numbers as one
simulation per human).

Goals: ``Observation.agent_goal`` is PRIVILEGED (each human's true goal; the ORCA world fills it, as
CrowdNav's look-ahead read it from the simulator). ``goals="privileged"`` uses it where it is finite and
falls back to the human's current velocity as its preferred velocity elsewhere; ``goals="velocity"``
never reads it (each human is assumed to want to keep its current velocity).

``pyrvo`` is imported when an :class:`OrcaStep` is built (not when this module is); without it
:class:`ImportError` says how to install it.
"""

from __future__ import annotations

import numpy as np

GOAL_SOURCES = ("privileged", "velocity")
INSTALL_HINT = "the ORCA look-ahead needs the RVO2 bindings: pip install pyrvo"


def _pyrvo():
    try:
        import pyrvo
    except ImportError:
        raise ImportError(INSTALL_HINT) from None
    return pyrvo


def preferred_velocities(pos: np.ndarray, goals: np.ndarray | None, vel: np.ndarray, v_pref: float = 1.0) -> tuple[np.ndarray, int]:
    """(N, 2) preferred velocities (toward the goal: ``v_pref`` long, or the full vector when closer than
    ``v_pref`` m; the current velocity where the goal is unknown) and how many goals were used."""
    pref = np.array(vel, dtype=float).reshape(-1, 2)
    if goals is None:
        return pref, 0
    g = np.asarray(goals, dtype=float).reshape(-1, 2)
    known = np.isfinite(g).all(axis=1)
    d = g[known] - pos[known]
    dist = np.hypot(d[:, 0], d[:, 1])
    scale = np.where(dist > v_pref, v_pref / np.maximum(dist, 1e-12), 1.0)
    pref[known] = d * scale[:, None]
    return pref, int(known.sum())


class OrcaStep:
    """The humans' next (positions, velocities) after one step of ``dt`` seconds."""

    name = "orca"

    def __init__(self, dt: float = 0.25, goals: str = "privileged", safety_space: float = 0.1, neighbor_dist: float = 10.0,
                 max_neighbors: int = 10, time_horizon: float = 5.0, time_horizon_obst: float = 5.0,
                 max_speed: float = 1.0, robot_visible: bool = True):
        if goals not in GOAL_SOURCES:
            raise ValueError(f"goals must be one of {', '.join(GOAL_SOURCES)}, got {goals!r}")
        self.dt, self.goals, self.safety_space = float(dt), goals, float(safety_space)
        self.params = (float(neighbor_dist), int(max_neighbors), float(time_horizon), float(time_horizon_obst))
        self.max_speed = float(max_speed)
        self.robot_visible = bool(robot_visible)
        _pyrvo()  # fail when the planner is built, not at its first step
        self.goals_used = 0
        self._sim = None
        self._n = -1

    def _simulator(self, n: int, radii: np.ndarray, dt: float):
        """A cached RVO2 simulation of ``n`` agents (rebuilt when the count, radii or dt change)."""
        key = (n, tuple(np.round(radii, 9)), dt)
        if self._sim is None or self._n != key:
            rvo = _pyrvo()
            sim = rvo.RVOSimulator(dt, *self.params, 0.3, self.max_speed)
            for r in radii:
                sim.add_agent((0.0, 0.0), *self.params, float(r) + 0.01 + self.safety_space, self.max_speed, (0.0, 0.0))
            self._sim, self._n = sim, key
        return self._sim

    def solve(self, pos, vel, radii, pref, dt: float | None = None) -> np.ndarray:
        """(M, 2) new ORCA velocities of M agents (positions, current and preferred velocities, radii) after
        one RVO2 step of all of them together."""
        m = len(pos)
        sim = self._simulator(m, np.asarray(radii, dtype=float), float(self.dt if dt is None else dt))
        for i in range(m):
            sim.set_agent_position(i, (float(pos[i][0]), float(pos[i][1])))
            sim.set_agent_velocity(i, (float(vel[i][0]), float(vel[i][1])))
            sim.set_agent_pref_velocity(i, (float(pref[i][0]), float(pref[i][1])))
        sim.do_step()
        return np.array([sim.get_agent_velocity(i).to_tuple() for i in range(m)], dtype=float).reshape(m, 2)

    def velocities(self, pos, vel, radii, goals, robot_pos, robot_vel, robot_radius: float, dt: float | None = None) -> np.ndarray:
        """(N, 2) the humans' new ORCA velocities."""
        pos = np.asarray(pos, dtype=float).reshape(-1, 2)
        vel = np.asarray(vel, dtype=float).reshape(-1, 2)
        n = len(pos)
        if n == 0:
            self.goals_used = 0
            return np.zeros((0, 2))
        radii = np.broadcast_to(np.asarray(radii, dtype=float), (n,))
        pref, self.goals_used = preferred_velocities(pos, goals if self.goals == "privileged" else None, vel)
        if not self.robot_visible:
            return self.solve(pos, vel, radii, pref, dt)
        robot = np.asarray(robot_pos, dtype=float)[None, :2]
        return self.solve(np.concatenate([pos, robot]), np.concatenate([vel, np.asarray(robot_vel, dtype=float)[None]]),
                          np.append(radii, robot_radius), np.concatenate([pref, np.zeros((1, 2))]), dt)[:n]

    def next_states(self, pos, vel, radii, goals, robot_pos, robot_vel, robot_radius: float, dt: float | None = None):
        """(next positions (N, 2), next velocities (N, 2))."""
        dt = float(self.dt if dt is None else dt)
        v = self.velocities(pos, vel, radii, goals, robot_pos, robot_vel, robot_radius, dt)
        return np.asarray(pos, dtype=float).reshape(-1, 2) + v * dt, v


class ConstantVelocityStep:
    """The humans keep their current velocity for the step (SARL-CV's look-ahead)."""

    name = "cv"
    goals_used = 0

    def __init__(self, dt: float = 0.25):
        self.dt = float(dt)

    def next_states(self, pos, vel, radii, goals, robot_pos, robot_vel, robot_radius: float, dt: float | None = None):
        dt = float(self.dt if dt is None else dt)
        pos = np.asarray(pos, dtype=float).reshape(-1, 2)
        vel = np.asarray(vel, dtype=float).reshape(-1, 2)
        return pos + vel * dt, vel.copy()
