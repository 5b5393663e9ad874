"""Reading every agent out of SUMO once per control step, and the Frame built from the reads.

Two readers, measured (``benchmarks/sim_reads.py``, docs/speed.md): on libsumo, direct getters on
SUMO's id lists at the control step (:class:`DirectReader`) cost half what variable or context
subscriptions cost, because SUMO updates subscriptions at every SUMO sub-step; over traci,
subscriptions (:class:`SubscriptionReader`) save a socket round trip per value. Both give the same
values; frames are identical (tested).

:class:`FrameBuilder` gathers the values by C-level iteration (``map`` into ``np.fromiter``), never a
Python loop per agent, and caches the per-agent constants (ids, kind, size) until the agent set changes.
"""

from __future__ import annotations

import itertools
import math
import operator

import numpy as np
from traci.constants import (  # the same numbers in libsumo
    VAR_ANGLE,
    VAR_ARRIVED_VEHICLES_IDS,
    VAR_DEPARTED_PERSONS_IDS,
    VAR_DEPARTED_VEHICLES_IDS,
    VAR_POSITION,
    VAR_SPEED,
    VAR_TIME,
    VAR_TIMELOSS,
)

from planner.compiled import jit
from planner.types import PED_RADIUS, PEDESTRIAN, VEHICLE
from sumo_crowd.worlds.sumo.robot import ROBOT_ID
from sumo_crowd.worlds.base import Frame, fast_frame

_VEHICLE_VARS = [VAR_POSITION, VAR_ANGLE, VAR_SPEED, VAR_TIMELOSS]
_PERSON_VARS = [VAR_POSITION, VAR_ANGLE, VAR_SPEED]
_get_pos, _get_angle, _get_speed, _get_time_loss = (
    operator.itemgetter(v) for v in (VAR_POSITION, VAR_ANGLE, VAR_SPEED, VAR_TIMELOSS)
)
_chain = itertools.chain
_from_iterable = itertools.chain.from_iterable


class DirectReader:
    """libsumo getters, bound once: the extension's built-in functions where libsumo exposes them
    (``map`` then iterates in C, without the Python wrapper call per value)."""

    def __init__(self, s):
        ext = getattr(s, "_libsumo", None)

        def fn(domain: str, name: str):
            return getattr(ext, f"{domain}_{name}", None) or getattr(getattr(s, domain), name)

        self.sim = s
        self.person_ids, self.vehicle_ids = fn("person", "getIDList"), fn("vehicle", "getIDList")
        self.p_pos, self.p_angle, self.p_speed = (fn("person", n) for n in ("getPosition", "getAngle", "getSpeed"))
        self.v_pos, self.v_angle, self.v_speed = (fn("vehicle", n) for n in ("getPosition", "getAngle", "getSpeed"))
        self.v_time_loss = fn("vehicle", "getTimeLoss")
        self.sim_time = s.simulation.getTime
        self._arrived_n, self._arrived_ids = fn("simulation", "getArrivedNumber"), fn("simulation", "getArrivedIDList")

    def subscribe(self) -> None:
        """Nothing: the robot's end of route is asked after each SUMO step (:meth:`robot_arrived`), one
        integer in the common case, instead of a subscription SUMO fills at every step."""

    def robot_arrived(self) -> bool:
        """Whether SUMO ended the robot's route in the last SUMO step."""
        return self._arrived_n() > 0 and ROBOT_ID in self._arrived_ids()

    def time(self) -> float:
        return self.sim_time()

    def read(self, robot, time_loss: dict):
        """(person ids, vehicle ids, x/y, angle and speed iterators); updates a SUMO-driven robot and
        the vehicles' time loss."""
        pids = self.person_ids()
        vids = self.vehicle_ids()
        if ROBOT_ID in vids:
            if robot is not None and robot.mode == "sumo":
                robot.update_from_sumo(self.v_pos(ROBOT_ID), self.v_angle(ROBOT_ID), self.v_speed(ROBOT_ID))
            vids = [vid for vid in vids if vid != ROBOT_ID]
        if vids:
            time_loss.update(zip(vids, map(self.v_time_loss, vids)))
            return (
                pids,
                vids,
                _chain(_from_iterable(map(self.p_pos, pids)), _from_iterable(map(self.v_pos, vids))),
                _chain(map(self.p_angle, pids), map(self.v_angle, vids)),
                _chain(map(self.p_speed, pids), map(self.v_speed, vids)),
            )
        return pids, vids, _from_iterable(map(self.p_pos, pids)), map(self.p_angle, pids), map(self.p_speed, pids)


class SubscriptionReader:
    """TraCI subscriptions set up as agents depart: a control step costs no extra round trip (the
    results, and the simulation time, come with each ``simulationStep`` reply)."""

    def __init__(self, s):
        self.sim = s
        self._time = 0.0

    def subscribe(self) -> None:
        # VAR_TIME too: the Frame's time then comes with the step's reply (traci: one round trip less)
        self.sim.simulation.subscribe([VAR_DEPARTED_VEHICLES_IDS, VAR_DEPARTED_PERSONS_IDS, VAR_ARRIVED_VEHICLES_IDS, VAR_TIME])

    def after_substep(self, results: dict, robot) -> None:
        s = self.sim
        self._time = results[VAR_TIME]
        vids = results.get(VAR_DEPARTED_VEHICLES_IDS)
        if vids:
            for vid in vids:
                if vid == ROBOT_ID and robot is not None and robot.mode == "planner":
                    continue  # its state is ours (the unicycle); only sumo mode reads it back
                s.vehicle.subscribe(vid, _VEHICLE_VARS)
        pids = results.get(VAR_DEPARTED_PERSONS_IDS)
        if pids:
            for pid in pids:
                s.person.subscribe(pid, _PERSON_VARS)

    def time(self) -> float:
        return self._time

    def read(self, robot, time_loss: dict):
        s = self.sim
        vres = s.vehicle.getAllSubscriptionResults()
        pres = s.person.getAllSubscriptionResults()
        rres = vres.get(ROBOT_ID)
        if rres is not None:
            if robot is not None and robot.mode == "sumo":
                robot.update_from_sumo(rres[VAR_POSITION], rres[VAR_ANGLE], rres[VAR_SPEED])
            vids = [vid for vid in vres if vid != ROBOT_ID]
            vvals = [vres[vid] for vid in vids]
        else:
            vids, vvals = list(vres), list(vres.values())
        if vids:
            time_loss.update(zip(vids, map(_get_time_loss, vvals)))
        vals = [*pres.values(), *vvals]
        return tuple(pres), vids, _from_iterable(map(_get_pos, vals)), map(_get_angle, vals), map(_get_speed, vals)


@jit
def frame_kernel(xy, angle_speed, half, n_ped, vel):
    """SUMO's reads -> the Frame's arrays, in place, one pass (8 numpy calls cost ~10x more at ~15 agents).

    ``angle_speed[0]``: SUMO's clockwise-from-north degrees -> heading = radians((90 - angle + 180)
    mod 360 - 180), counter-clockwise from x in [-pi, pi); ``vel`` = speed ``angle_speed[1]`` times
    (cos, sin) of it; vehicles' rows ``n_ped:`` of ``xy`` from front bumper to centre (``half``: (N, 1)
    half lengths; pedestrians are where SUMO says). The same operations as numpy's ``subtract``,
    ``remainder``, ``radians`` (times pi/180), ``cos`` and ``sin``: the same bits (tested)."""
    for i in range(xy.shape[0]):
        h = ((270.0 - angle_speed[0, i]) % 360.0 - 180.0) * (math.pi / 180.0)
        angle_speed[0, i] = h
        c, s = math.cos(h), math.sin(h)
        if i >= n_ped:
            xy[i, 0] -= half[i, 0] * c
            xy[i, 1] -= half[i, 0] * s
        v = angle_speed[1, i]
        vel[i, 0] = c * v
        vel[i, 1] = s * v


class FrameBuilder:
    """Frames from reads: pedestrians, then vehicles, each in SUMO's id order."""

    def __init__(self, vehicle_size):
        self._vehicle_size = vehicle_size  # id -> (length, width), asked once per vehicle (fixed type)
        self._sizes: dict[str, tuple[float, float]] = {}
        self._agents: tuple = (None,)

    def build(self, t: float, step: int, robot_state: np.ndarray, pids, vids, xy_it, angle_it, speed_it) -> Frame:
        ids = (*pids, *vids)
        cached = self._agents
        if ids != cached[0]:
            cached = self._agents = self._constants(ids, len(pids))
        ids, kind, half, size, n_ped = cached
        n = len(ids)
        xy = np.fromiter(xy_it, float, 2 * n).reshape(n, 2)
        angle_speed = np.fromiter(_chain(angle_it, speed_it), float, 2 * n).reshape(2, n)
        vel = np.empty((n, 2))
        frame_kernel(xy, angle_speed, half, n_ped, vel)  # angle_speed[0] becomes the heading
        return fast_frame(t, step, robot_state, ids, kind.copy(), xy, vel, angle_speed[0], size.copy())

    def _constants(self, ids: tuple[str, ...], n_ped: int):
        """(ids, kind, vehicles' half length (V, 1), size (N, 2), pedestrians) of an agent set."""
        n = len(ids)
        kind = np.full(n, VEHICLE, dtype=np.int8)
        kind[:n_ped] = PEDESTRIAN
        size = np.full((n, 2), 2 * PED_RADIUS)
        sizes = self._sizes
        for i in range(n_ped, n):
            if ids[i] not in sizes:
                sizes[ids[i]] = self._vehicle_size(ids[i])
            size[i] = sizes[ids[i]]
        half = 0.5 * size[:, :1]
        half[:n_ped] = 0.0
        return ids, kind, half, size, n_ped
