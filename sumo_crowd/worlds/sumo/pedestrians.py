"""``--pedestrians reactive``: a crowd model drives the local motion of SUMO's walking persons.

SUMO keeps what it is good at: the network, the demand, each person's route (``person.getEdges``), the
cars, and the end of each walk. Once per control step, for every person on a walk,
:class:`SumoPedestrians` builds the model's inputs — a local goal, the next waypoint of its walk
(:mod:`sumo_crowd.worlds.sumo.walk_paths`: along its route's sidewalks and over the junctions' walking
areas and crossings; the one after next when the straight line there is walkable), its velocity, the K
nearest other persons, the vehicles (the robot's real footprint and velocity, SUMO's cars) and the
walkable area — steps the model (:mod:`sumo_crowd.crowd`, which knows nothing of SUMO) over the control
step, and places each person on its way there at every SUMO sub-step with ``person.moveToXY``
(keepRoute=3: SUMO matches it to the nearest place on its own route, so its route progress goes on, but
leaves it exactly where the model put it, also on walking areas and crossings). A person within
``RELEASE_M`` of its arrival point has arrived (SUMO removes it).

The model's positions are the walkers' truth: the Frames carry them (SUMO's own record of a walker can
differ where it maps a walker beyond a wide lane's end back onto the lane; only SUMO's cars see that),
and the next control step starts from them. The hard limits (no step above 2.5 m/s, none out of the walkable area, no new overlap above 0.1 m) hold
at every control step and, by linear interpolation, at every sub-step.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sumo_crowd.crowd import compiled_step, kernels
from sumo_crowd.crowd.base import CrowdModel, CrowdState, Scene, nearest_neighbours
from sumo_crowd.worlds.sumo.walk_paths import walk_geometry

KEEP_ROUTE = 3
"""moveToXY keepRoute bits: 1 match on the walker's route, 2 place it exactly (off its lanes too)."""
MATCH_THRESHOLD = 100.0
RELEASE_M = 0.6
REACH_M = 0.8
"""A waypoint counts as reached within this distance (m)."""
LINE_CLEARANCE_M = 0.2
K_NEIGHBOURS = 8
NEIGHBOUR_RADIUS_M = 10.0
NATURAL_ANGLE = -1073741824.0
"""libsumo's INVALID_DOUBLE_VALUE: SUMO draws the walker along its motion."""
WALKING = 2  # libsumo stage type of a walk
LINE_POINTS = 12
"""Points checked on the straight line to the waypoint after next."""


@dataclass(frozen=True)
class SumoPersonApi:
    """What :class:`SumoPedestrians` needs of a running SUMO: the TraCI API's person and vehicle calls it
    makes, bound once (libsumo and a traci connection both offer them as ``sim.person.*`` /
    ``sim.vehicle.*``; :meth:`of` binds them)."""

    person_ids: Callable
    person_position: Callable
    person_angle: Callable
    person_speed: Callable
    person_max_speed: Callable
    person_stage: Callable
    person_remove: Callable
    person_move_to_xy: Callable
    """``person.moveToXY(id, edge, x, y, angle, keepRoute, matchThreshold)``."""
    vehicle_ids: Callable
    vehicle_position: Callable
    vehicle_angle: Callable
    vehicle_speed: Callable
    vehicle_length: Callable
    vehicle_width: Callable

    @classmethod
    def of(cls, sim) -> "SumoPersonApi":
        """The calls of ``sim``: the libsumo module or a traci connection. On libsumo, ``moveToXY`` is
        the extension's own function (the same call without the Python wrapper's frame: identical
        trajectories, 2 % less loop time; ``benchmarks/reactive_handoff.py``)."""
        p, v = sim.person, sim.vehicle
        lib = sys.modules.get("libsumo")
        move = lib._libsumo.person_moveToXY if lib is not None and sim is lib else p.moveToXY
        return cls(p.getIDList, p.getPosition, p.getAngle, p.getSpeed, p.getMaxSpeed, p.getStage, p.remove,
                   move, v.getIDList, v.getPosition, v.getAngle, v.getSpeed, v.getLength, v.getWidth)


def neighbours(pos: np.ndarray, vel: np.ndarray, k: int):
    """:func:`~sumo_crowd.crowd.base.nearest_neighbours`, compiled where there are enough walkers."""
    k = min(k, len(pos) - 1)
    if k < 1:
        return nearest_neighbours(pos, vel, k)
    return compiled_step.neighbours_kernel(np.ascontiguousarray(pos, dtype=float), np.ascontiguousarray(vel, dtype=float),
                                     k, NEIGHBOUR_RADIUS_M)


class SumoPedestrians:
    """Drives SUMO persons with a :class:`~sumo_crowd.crowd.base.CrowdModel` (see the module doc)."""

    def __init__(self, model: CrowdModel, net_file, control_dt: float, n_sub: int):
        self.model = model
        self.geometry = walk_geometry(net_file)
        self.walkable = self.geometry.walkable
        self.dt = control_dt
        self.n_sub = n_sub
        self._vel: dict[str, np.ndarray] = {}
        self._pos: dict[str, np.ndarray] = {}  # where the model put each walker it drives (the truth)
        self._v0: dict[str, float] = {}
        self._route: dict[str, list] = {}  # pid -> [waypoints, index of the next one]
        self._sizes: dict[str, tuple[float, float]] = {}  # vehicle id -> (length, width)
        self._plan: tuple = ((), None, None)  # (ids, positions now, at the control step's end)
        self._k = 0
        self.api: SumoPersonApi | None = None

    def bind(self, api: SumoPersonApi) -> None:
        """Drive the persons of the SUMO run behind ``api`` (the world binds it at each start)."""
        self.api = api
        self._sizes = {}

    # ---------------------------------------------------------------------------------------------
    def _walk(self, pid: str, xy: np.ndarray) -> list | None:
        """[waypoints, next index] of a person on a walk (built at first sight), None otherwise."""
        if pid not in self._route:
            stage = self.api.person_stage(pid)
            if stage.type != WALKING:
                return None
            wps = self.geometry.waypoints(tuple(stage.edges), xy, float(stage.arrivalPos))
            self._route[pid] = [wps, 0] if wps else None
        return self._route[pid]

    def _goal(self, pid: str, xy: np.ndarray) -> tuple | None:
        """(the next waypoint, the one after it or None) of the local goal (see the module doc; the
        line check is batched in :meth:`_goals`); None when SUMO should finish the walk."""
        walk = self._walk(pid, xy)
        if walk is None:
            return None
        wps, i = walk
        last = len(wps) - 1
        x, y = float(xy[0]), float(xy[1])
        while i < last and min(math.hypot(wps[i][0] - x, wps[i][1] - y),
                               math.hypot(wps[i + 1][0] - x, wps[i + 1][1] - y)) < REACH_M:
            i += 1
        walk[1] = i
        if i == last:
            return None if math.hypot(wps[i][0] - x, wps[i][1] - y) < RELEASE_M else (wps[i], None)
        return wps[i], wps[i + 1]

    def _goals(self, pos: np.ndarray, nexts: list, aheads: list) -> np.ndarray:
        """(P, 2) local goals: the waypoint after next where the straight line there is walkable."""
        goals = np.array(nexts, float)
        has = [j for j, a in enumerate(aheads) if a is not None]
        if not has or self.walkable is None:
            return goals
        ahead = np.array([aheads[j] for j in has], float)
        ok = kernels.lines_walkable(np.ascontiguousarray(pos[has]), ahead, LINE_POINTS, LINE_CLEARANCE_M,
                                    *self.walkable.raster())
        goals[np.array(has)[ok]] = ahead[ok]
        return goals

    def _vehicles(self, robot) -> np.ndarray:
        """(1, V, 6) the robot (its real footprint and velocity) and SUMO's cars."""
        a = self.api
        rows = []
        if robot is not None and not robot.arrived:
            x, y, h, v = robot.placed
            rows.append((x, y, h, v, robot.spec.robot_length, robot.spec.robot_width))
        sizes = self._sizes
        for vid in a.vehicle_ids():
            if vid == "robot":
                continue
            fx, fy = a.vehicle_position(vid)
            h = math.radians(90.0 - a.vehicle_angle(vid))
            size = sizes.get(vid)
            if size is None:  # a vehicle's type, so its length and width, is fixed: asked once
                size = sizes[vid] = (a.vehicle_length(vid), a.vehicle_width(vid))
            length = size[0]
            rows.append((fx - 0.5 * length * math.cos(h), fy - 0.5 * length * math.sin(h), h,
                         a.vehicle_speed(vid), length, size[1]))
        return np.asarray(rows, float).reshape(1, -1, 6)

    def plan(self, robot) -> None:
        """Read the persons, step the model over one control step; :meth:`place` then plays it out."""
        a = self.api
        self._k = 0
        ids, goals, pos, vel, v0 = [], [], [], [], []
        for pid in a.person_ids():
            mine = self._pos.get(pid)
            xy = mine if mine is not None else np.asarray(a.person_position(pid), float)
            local = self._goal(pid, xy)
            if local is None:
                self._vel.pop(pid, None)
                self._pos.pop(pid, None)
                if self._route.get(pid) is not None:  # at its arrival point: the walk ends here
                    a.person_remove(pid)
                    del self._route[pid]
                continue
            if pid not in self._v0:
                self._v0[pid] = float(min(max(a.person_max_speed(pid), 0.5), 2.0))
            v = self._vel.get(pid)
            if v is None:
                h = math.radians(90.0 - a.person_angle(pid))
                v = a.person_speed(pid) * np.array([math.cos(h), math.sin(h)])
            ids.append(pid)
            goals.append(local)
            pos.append(xy)
            vel.append(v)
            v0.append(self._v0[pid])
        if not ids:
            self._plan = ((), None, None)
            return
        pos, vel = np.array(pos), np.array(vel)
        state = CrowdState(pos, vel, self._goals(pos, [g[0] for g in goals], [g[1] for g in goals]), np.array(v0))
        nb = neighbours(pos, vel, K_NEIGHBOURS)
        veh = self._vehicles(robot)
        scene = Scene(nb[0], nb[1], nb[2], veh, np.ones(veh.shape[:2], bool), nb[3], self.walkable)
        new, new_vel = self.model.step(state, scene, self.dt)
        self._vel = dict(zip(ids, new_vel))
        self._pos = dict(zip(ids, new))
        self._plan = (tuple(ids), pos, new)

    def patch(self, frame) -> None:
        """Write the model's positions and velocities of the walkers it drives into a Frame (in place)."""
        mine, vel = self._pos, self._vel
        if not mine:
            return
        for i, aid in enumerate(frame.ids):
            p = mine.get(aid)
            if p is not None:
                frame.pos[i] = p
                v = vel[aid]
                frame.vel[i] = v
                if v[0] or v[1]:
                    frame.heading[i] = math.atan2(v[1], v[0])

    def place(self) -> None:
        """Put every planned person where it is at the coming sub-step (linear between the plan's ends)."""
        ids = self._plan[0]
        if not ids or self._k >= self.n_sub:
            return
        self._k += 1
        _, old, new = self._plan
        at = old + (new - old) * (self._k / self.n_sub)
        move = self.api.person_move_to_xy
        for pid, (x, y) in zip(ids, at.tolist()):
            try:
                move(pid, "", x, y, NATURAL_ANGLE, KEEP_ROUTE, MATCH_THRESHOLD)
            except Exception:  # no place on its route near there: SUMO walks it this step
                self._vel.pop(pid, None)
                self._pos.pop(pid, None)
