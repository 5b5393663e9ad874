"""Who moved into whom: the geometry of one robot-agent encounter, from a tracks table.

The *line between them* runs from the nearest point of the robot's footprint to the nearest point
of the agent's body (pedestrians: discs of :data:`planner.types.PED_RADIUS`; vehicles: rectangles),
measured at the last step *before* the contact (or before the near miss began), where the two are
still apart. Its unit vector ``u`` points from the robot to the agent.

Over the step into the contact, each body's velocity is its displacement divided by the step's
duration. The *closing speed* splits into what each body's own motion did to the gap between them:

* ``robot_part``: how fast the robot's own motion over the step (driving and turning: its pose before
  against its pose after, the agent held where it was) closed the gap (positive: the robot drove or
  turned into the agent) -- the summary's ``collision_approach_mps``. For a robot driving straight at
  a flat face this is ``v_robot . u``; it also sees a rectangle that turns on the spot and sweeps a
  corner or its side into the agent, which the centre's velocity does not;
* ``agent_part``: the same for the agent's motion, the robot held at its pose before (positive: it
  walked or drove into the robot).

The robot is a rectangle ``length x width`` at its heading, or a disc of diameter ``length`` when
its shape is ``"disc"`` (``RobotSpec.shape``, the summary's ``robot_shape``; anything else, or an
older batch without it, means a rectangle).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from planner.tracks import ROBOT_ID
from planner.types import DISC, PED_RADIUS, PEDESTRIAN, RECT, VEHICLE
from sumo_crowd.episode.collisions import clearances

AT_FAULT_MPS = 0.2
"""A collision counts as *robot at fault* when the robot's own motion (driving or turning) closed the gap
to the agent faster than this."""


def robot_shape_of(spec) -> str:
    """The footprint of a RobotSpec: ``"disc"`` or ``"rect"`` (a spec without ``shape`` is a rectangle)."""
    return DISC if str(getattr(spec, "shape", RECT)) == DISC else RECT


def robot_dims(spec) -> tuple[float, float]:
    """(length, width) of the footprint as the tracks record it (a disc: its diameter twice)."""
    return float(spec.length), float(spec.width)


def robot_clearances(robot, shape: str, length: float, width: float, kind, pos, heading, size) -> np.ndarray:
    """Signed clearance (N,) between the robot footprint and each agent (:func:`safety.clearances`)."""
    return clearances(robot, length, width, kind, pos, heading, size, DISC if shape == DISC else RECT)


def _box_corners(centre, heading, half) -> np.ndarray:
    c, s = math.cos(heading), math.sin(heading)
    local = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=float) * half
    return centre + local @ np.array([[c, s], [-s, c]])


def _clamp_to_box(point, centre, heading, half) -> np.ndarray:
    """Nearest point of a box to ``point`` (the point itself when inside)."""
    c, s = math.cos(heading), math.sin(heading)
    d = point - centre
    local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
    local = np.clip(local, -half, half)
    return centre + np.array([c * local[0] - s * local[1], s * local[0] + c * local[1]])


def nearest_points(robot_pose, shape: str, length: float, width: float, kind: int, agent_xy, agent_heading: float,
                   agent_size) -> tuple[np.ndarray, np.ndarray]:
    """(point on the robot, point on the agent) closest to each other (centres when they overlap)."""
    r_xy, r_h = np.asarray(robot_pose[:2], float), float(robot_pose[2])
    a_xy = np.asarray(agent_xy, float)
    r_half = np.array([length / 2.0, width / 2.0])
    a_half = np.asarray(agent_size, float) / 2.0

    def on_robot(p):
        if shape == DISC:
            d = p - r_xy
            n = np.hypot(*d)
            return r_xy + (d / n * length / 2.0 if n > length / 2.0 else d)
        return _clamp_to_box(p, r_xy, r_h, r_half)

    if int(kind) != VEHICLE:  # a disc: the nearest robot point to its centre, then towards it
        p_r = on_robot(a_xy)
        d = a_xy - p_r
        n = np.hypot(*d)
        if n <= PED_RADIUS:
            return r_xy, a_xy
        return p_r, a_xy - d / n * PED_RADIUS
    candidates = []
    if shape == DISC:
        p_a = _clamp_to_box(r_xy, a_xy, agent_heading, a_half)
        candidates.append((on_robot(p_a), p_a))
    else:
        candidates += [(_clamp_to_box(q, r_xy, r_h, r_half), q) for q in _box_corners(a_xy, agent_heading, a_half)]
        candidates += [(q, _clamp_to_box(q, a_xy, agent_heading, a_half)) for q in _box_corners(r_xy, r_h, r_half)]
    p_r, p_a = min(candidates, key=lambda pq: float(np.hypot(*(pq[1] - pq[0]))))
    if np.hypot(*(p_a - p_r)) < 1e-9:
        return r_xy, a_xy
    return p_r, p_a


def unit_towards_agent(robot_pose, shape, length, width, kind, agent_xy, agent_heading, agent_size) -> np.ndarray:
    p_r, p_a = nearest_points(robot_pose, shape, length, width, kind, agent_xy, agent_heading, agent_size)
    d = p_a - p_r
    n = float(np.hypot(*d))
    if n < 1e-9:
        d = np.asarray(agent_xy, float) - np.asarray(robot_pose[:2], float)
        n = float(np.hypot(*d))
    return d / n if n > 1e-9 else np.array([1.0, 0.0])


def _kind_code(kind: str) -> int:
    return VEHICLE if kind == "vehicle" else PEDESTRIAN


def _velocity(before: pd.Series, after: pd.Series) -> np.ndarray:
    dt = float(after["t"] - before["t"])
    if dt > 0:
        return np.array([after["x"] - before["x"], after["y"] - before["y"]], float) / dt
    return np.array([after["vx"], after["vy"]], float)


def _gap(robot: pd.Series, agent: pd.Series, shape: str) -> float:
    """Signed clearance between the robot and the agent at the poses of these two track rows."""
    return float(robot_clearances(np.array([robot["x"], robot["y"], robot["heading"], 0.0]), shape,
                                  float(robot["length"]), float(robot["width"]), np.array([_kind_code(str(agent["kind"]))]),
                                  np.array([[agent["x"], agent["y"]]], float), np.array([float(agent["heading"])]),
                                  np.array([[agent["length"], agent["width"]]], float))[0])


def encounter(tracks: pd.DataFrame, agent_id: str, step: int, shape: str = RECT) -> dict:
    """Speeds and the closing-speed split of the robot and ``agent_id`` over the step into ``step``.

    Returns ``robot_speed``, ``agent_speed`` (m/s, over that step), ``robot_part``, ``agent_part``,
    ``closing`` (m/s, see module docstring), ``kind`` ("pedestrian"/"vehicle") and ``before_step``
    (the step the line between them was measured at). NaNs where the rows are missing.
    """
    nan = {"robot_speed": math.nan, "agent_speed": math.nan, "robot_part": math.nan, "agent_part": math.nan,
           "closing": math.nan, "kind": "", "before_step": -1}
    robot = tracks[tracks["agent_id"] == ROBOT_ID].set_index("step")
    agent = tracks[tracks["agent_id"] == agent_id].set_index("step")
    if step not in robot.index or step not in agent.index:
        return nan
    prev = step - 1 if (step - 1 in robot.index and step - 1 in agent.index) else step
    r0, r1, a0, a1 = robot.loc[prev], robot.loc[step], agent.loc[prev], agent.loc[step]
    kind = str(a1["kind"])
    if prev == step:
        v_r, v_a = np.array([r1["vx"], r1["vy"]], float), np.array([a1["vx"], a1["vy"]], float)
    else:
        v_r, v_a = _velocity(r0, r1), _velocity(a0, a1)
    dt = float(r1["t"] - r0["t"])
    before = _gap(r0, a0, shape) if prev != step and dt > 0 else 0.0
    if before > 0:  # still apart: what each one's own motion did to the gap
        robot_part, agent_part = (before - _gap(r1, a0, shape)) / dt, (before - _gap(r0, a1, shape)) / dt
    else:  # already touching (or one row): the velocities along the line between the centres' nearest points
        u = unit_towards_agent([r0["x"], r0["y"], r0["heading"]], shape, float(r0["length"]), float(r0["width"]),
                               _kind_code(kind), [a0["x"], a0["y"]], float(a0["heading"]), [a0["length"], a0["width"]])
        robot_part, agent_part = float(v_r @ u), float(-(v_a @ u))
    return {"robot_speed": float(np.hypot(*v_r)), "agent_speed": float(np.hypot(*v_a)), "robot_part": robot_part,
            "agent_part": agent_part, "closing": robot_part + agent_part, "kind": kind, "before_step": int(prev)}


def step_clearances(tracks: pd.DataFrame, step: int, shape: str = RECT) -> pd.Series:
    """Clearance of every agent to the robot at one step, indexed by agent id."""
    at = tracks[tracks["step"] == step]
    robot = at[at["agent_id"] == ROBOT_ID]
    agents = at[at["agent_id"] != ROBOT_ID]
    if robot.empty or agents.empty:
        return pd.Series(dtype=float)
    r = robot.iloc[0]
    c = robot_clearances(np.array([r["x"], r["y"], r["heading"], 0.0]), shape, float(r["length"]), float(r["width"]),
                         np.array([_kind_code(k) for k in agents["kind"]]), agents[["x", "y"]].to_numpy(float),
                         agents["heading"].to_numpy(float), agents[["length", "width"]].to_numpy(float))
    return pd.Series(c, index=agents["agent_id"].to_numpy())


COLLISION_FIELDS = ("collision_kind", "collision_robot_speed", "collision_agent_speed", "collision_approach_mps")


def collision_fields(tracks: pd.DataFrame, outcome: str, shape: str = RECT) -> dict:
    """The summary's collision fields: the agent nearest the robot at the episode's last step (the
    contact), its kind, both speeds over the step into contact and the robot's approach speed."""
    out = {"collision_kind": "", "collision_robot_speed": math.nan, "collision_agent_speed": math.nan,
           "collision_approach_mps": math.nan}
    robot_steps = tracks.loc[tracks["agent_id"] == ROBOT_ID, "step"]
    if outcome != "collision" or robot_steps.empty:
        return out
    last = int(robot_steps.max())
    c = step_clearances(tracks, last, shape)
    if c.empty:
        return out
    e = encounter(tracks, str(c.idxmin()), last, shape)
    out.update(collision_kind=e["kind"], collision_robot_speed=e["robot_speed"],
               collision_agent_speed=e["agent_speed"], collision_approach_mps=e["robot_part"])
    return out
