"""The simulator seam: what every backend (libsumo, traci, highway-env) offers the episode loop.

A simulator reports *all* agents each control step as a :class:`Frame` (for recording and safety);
``sumo_crowd.observe`` turns frames into planner :class:`~planner.types.Observation`s (sensing
radius, history buffers). The simulator never plans.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from planner.types import Action, RobotSpec


@dataclass(frozen=True)
class Frame:
    """Every agent's state at one control step (N agents, robot excluded).

    t: seconds since start; step: control step index;
    robot: (4,) [x, y, heading, speed], NaN when the run has no robot;
    ids: N str; kind: (N,) int8 (planner.types.PEDESTRIAN / VEHICLE);
    pos (N, 2), vel (N, 2), heading (N,), size (N, 2) [length, width];
    goal: (N, 2) each agent's true goal, or None where the world does not know it (PRIVILEGED: it
    becomes ``Observation.agent_goal``; the ORCA world fills it).
    """

    t: float
    step: int
    robot: np.ndarray
    ids: tuple[str, ...]
    kind: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    heading: np.ndarray
    size: np.ndarray
    goal: np.ndarray | None = None


def fast_frame(t, step, robot, ids, kind, pos, vel, heading, size, goal=None) -> Frame:
    """``Frame(t, step, ...)`` without the frozen dataclass's generated ``__init__`` (one
    ``object.__setattr__`` call per field): the same instance at a third of the cost, for worlds
    that build one every control step (tests check it matches ``Frame(...)`` field for field)."""
    frame = _new(Frame)
    d = frame.__dict__
    d["t"], d["step"], d["robot"], d["ids"], d["kind"] = t, step, robot, ids, kind
    d["pos"], d["vel"], d["heading"], d["size"], d["goal"] = pos, vel, heading, size, goal
    return frame


_new = object.__new__


@runtime_checkable
class Simulator(Protocol):
    """start -> (apply -> advance)* -> close.

    ``start(spec, seed, with_robot=True, robot_mode="planner")``: builds/loads the scenario and returns
    the first Frame. ``robot_mode="sumo"`` leaves the robot to the backend's own driver model on a route
    to the goal (``apply`` is then ignored). ``with_robot=False`` runs the same seed with no robot.
    ``advance`` runs one control step (possibly several simulator steps) and returns the new Frame;
    it raises ``sumo_crowd.errors.SimulationError`` when the simulator dies.
    ``stats()`` gives end-of-run figures of the simulator side (e.g. ``car_time_loss_s``).
    ``close`` is idempotent.

    After ``start``: ``goal`` is the (2,) goal position and ``robot_spec`` the robot's
    :class:`~planner.types.RobotSpec` (size, v_max, control dt) for this run.

    A backend whose own physics detects contacts between control steps (highway-env checks every
    sub-step, then pushes the cars apart) may set ``collision_message`` to a non-empty str; the
    episode loop then ends the run as a collision. SUMO backends leave it unset: SUMO does not
    reliably report contacts of a remote-controlled vehicle, so our own geometry decides there.

    The ``spec`` passed to ``start`` is any scenario object with at least: ``name`` (str),
    ``time_limit_s`` (float), ``sensing_radius`` (float, m) and ``goal_tolerance`` (float, m);
    SUMO backends take a ``sumo_crowd.scenarios.ScenarioSpec``.
    """

    goal: np.ndarray
    robot_spec: RobotSpec

    def start(self, spec, seed: int, *, with_robot: bool = True, robot_mode: str = "planner") -> Frame: ...

    def apply(self, action: Action) -> None: ...

    def advance(self) -> Frame: ...

    def stats(self) -> dict: ...

    def close(self) -> None: ...
