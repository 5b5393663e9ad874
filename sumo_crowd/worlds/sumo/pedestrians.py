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

from sumo_crowd.crowd import compiled_step
from sumo_crowd.crowd.base import CrowdModel, CrowdState, Scene, nearest_neighbours
from sumo_crowd.worlds.sumo import walk_kernels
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
        self._grid = (*self.walkable.raster(), True) if self.walkable is not None else (*compiled_step.NO_GRID, False)
        self.dt = control_dt
        self.n_sub = n_sub
        self._v0: dict[str, float] = {}
        self._route: dict[str, int | None] = {}  # pid -> its walk's row in _walks (None: no walk)
        self._wp = np.zeros((0, 2))  # every walk's waypoints, end to end
        self._walks = np.zeros((0, 3), np.int64)  # per walk: start and count in _wp, index of the next one
        self._sizes: dict[str, tuple[float, float]] = {}  # vehicle id -> (length, width)
        self._all_valid: dict[int, np.ndarray] = {}  # V -> (1, V) all True: the vehicles' valid mask
        self._row_of: dict[str, int] = {}  # the walkers the model drives -> their rows in _out
        self._out: tuple = (None, None)  # the model's last (positions, velocities): the walkers' truth
        self._plan: tuple = ((), [])  # (ids, [their positions at each sub-step of the control step])
        self._k = 0
        self.api: SumoPersonApi | None = None

    def bind(self, api: SumoPersonApi) -> None:
        """Drive the persons of the SUMO run behind ``api`` (the world binds it at each start)."""
        self.api = api
        self._sizes = {}

    # ---------------------------------------------------------------------------------------------
    def _walk(self, pid: str, xy: np.ndarray) -> int | None:
        """The row of a person's walk in the walk table (built at first sight;
        :mod:`~sumo_crowd.worlds.sumo.walk_kernels`), None when it is not on a walk."""
        stage = self.api.person_stage(pid)
        if stage.type != WALKING:
            return None  # asked again at its next sight
        wps = self.geometry.waypoints(tuple(stage.edges), xy, float(stage.arrivalPos))
        walk = None
        if wps:
            walk = len(self._walks)
            self._walks = np.concatenate([self._walks, np.array([[len(self._wp), len(wps), 0]], np.int64)])
            self._wp = np.concatenate([self._wp, np.array(wps, float).reshape(-1, 2)])
        self._route[pid] = walk
        return walk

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
        ids, pos, walks = [], [], []
        routes, row_of = self._route, self._row_of
        out_pos, out_vel = self._out
        for pid in a.person_ids():
            j = row_of.get(pid)
            xy = out_pos[j] if j is not None else np.asarray(a.person_position(pid), float)
            walk = routes[pid] if pid in routes else self._walk(pid, xy)
            if walk is None:  # not on a walk: SUMO moves it
                row_of.pop(pid, None)
                continue
            ids.append(pid)
            pos.append(xy)
            walks.append(walk)
        if not ids:
            self._plan = ((), [])
            return
        pos = np.array(pos)
        # the local goal: the waypoint after next where the straight line there is walkable
        goals, done, n_done = walk_kernels.local_goals(pos, self._wp, self._walks, np.array(walks, np.int64), REACH_M,
                                                       RELEASE_M, LINE_POINTS, LINE_CLEARANCE_M, *self._grid)
        if n_done:  # at its arrival point: the walk ends here
            for j in np.flatnonzero(done).tolist():
                pid = ids[j]
                row_of.pop(pid, None)
                a.person_remove(pid)
                del routes[pid]
            keep = ~done
            ids = [pid for pid, k in zip(ids, keep.tolist()) if k]
            pos, goals = pos[keep], goals[keep]
            if not ids:
                self._plan = ((), [])
                return
        vel, v0 = [], []
        speeds = self._v0
        for pid in ids:
            if pid not in speeds:
                speeds[pid] = float(min(max(a.person_max_speed(pid), 0.5), 2.0))
            j = row_of.get(pid)
            if j is None:
                h = math.radians(90.0 - a.person_angle(pid))
                vel.append(a.person_speed(pid) * np.array([math.cos(h), math.sin(h)]))
            else:
                vel.append(out_vel[j])
            v0.append(speeds[pid])
        vel = np.array(vel)
        state = CrowdState(pos, vel, goals, np.array(v0))
        nb = neighbours(pos, vel, K_NEIGHBOURS)
        veh = self._vehicles(robot)
        valid = self._all_valid.get(veh.shape[1])
        if valid is None:
            valid = self._all_valid[veh.shape[1]] = np.ones(veh.shape[:2], bool)
        scene = Scene(nb[0], nb[1], nb[2], veh, valid, nb[3], self.walkable)
        new, new_vel = self.model.step(state, scene, self.dt)
        self._row_of = {pid: j for j, pid in enumerate(ids)}
        self._out = (np.ascontiguousarray(new, dtype=float), np.ascontiguousarray(new_vel, dtype=float))
        # linear between the plan's ends, sub-step k of n at k / n of the way
        self._plan = (tuple(ids), walk_kernels.substeps(pos, self._out[0], self.n_sub).tolist())

    def patch(self, frame) -> None:
        """Write the model's positions and velocities of the walkers it drives into a Frame (in place)."""
        row_of = self._row_of
        if not row_of:
            return
        rows, src = [], []  # the Frame's rows of the model's walkers, and their rows in its output
        for i, aid in enumerate(frame.ids):
            j = row_of.get(aid)
            if j is not None:
                rows.append(i)
                src.append(j)
        if rows:
            walk_kernels.patch_rows(frame.pos, frame.vel, frame.heading, np.array(rows, np.int64),
                                    np.array(src, np.int64), *self._out)

    def place(self) -> None:
        """Put every planned person where the plan has it at the coming sub-step."""
        ids, at = self._plan
        if not ids or self._k >= self.n_sub:
            return
        self._k += 1
        move = self.api.person_move_to_xy
        for pid, (x, y) in zip(ids, at[self._k - 1]):
            try:
                move(pid, "", x, y, NATURAL_ANGLE, KEEP_ROUTE, MATCH_THRESHOLD)
            except Exception:  # no place on its route near there: SUMO walks it this step
                self._row_of.pop(pid, None)
