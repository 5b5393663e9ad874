"""The compiled social force step as a model calls it: a :class:`~sumo_crowd.crowd.base.Scene` packed into
the arguments of :mod:`sumo_crowd.crowd.kernels`, and the compiled neighbour search of the SUMO world."""

from __future__ import annotations

import math

import numpy as np

from planner.compiled import jit
from planner.road.drivable import DrivableMap
from sumo_crowd.crowd.base import BODY_RADIUS, MAX_OVERLAP
from sumo_crowd.crowd.constraints import SEPARATION_SWEEPS, SEPARATION_TARGET
from sumo_crowd.crowd.kernels import enforce_kernel, step_kernel


@jit
def neighbours_kernel(pos, vel, k, radius):
    """:func:`sumo_crowd.crowd.base.nearest_neighbours` (k >= 1, k <= P - 1), nearest first."""
    p = pos.shape[0]
    npos = np.zeros((p, k, 2))
    nvel = np.zeros((p, k, 2))
    valid = np.zeros((p, k), np.bool_)
    index = np.full((p, k), -1, np.int64)
    d = np.empty(p)
    for i in range(p):
        for j in range(p):
            dx, dy = pos[i, 0] - pos[j, 0], pos[i, 1] - pos[j, 1]
            d[j] = np.inf if j == i else math.sqrt(dx * dx + dy * dy)
        order = np.argsort(d, kind="mergesort")[:k]
        for m in range(k):
            j = order[m]
            npos[i, m, 0], npos[i, m, 1] = pos[j, 0], pos[j, 1]
            nvel[i, m, 0], nvel[i, m, 1] = vel[j, 0], vel[j, 1]
            if d[j] <= radius:
                valid[i, m] = True
                index[i, m] = j
    return npos, nvel, valid, index


NO_GRID = (np.zeros(4), 2, 2, 0.0, 0.0, 1.0)


def compilable(scene) -> bool:
    """Whether the kernels can take this scene (open space or a DrivableMap as its walkable area)."""
    return scene.walkable is None or isinstance(scene.walkable, DrivableMap)


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def pack(scene) -> tuple:
    """(nbr_pos, nbr_vel, nbr_valid, nbr_index, share_on, veh, veh_valid, flat, nx, ny, ox, oy, inv,
    has_walk) of a :class:`~sumo_crowd.crowd.base.Scene` (see :func:`compilable`)."""
    p, k = scene.nbr_valid.shape
    idx = scene.nbr_index
    share_on = idx is not None
    idx = np.full((p, k), -1, np.int64) if idx is None else np.ascontiguousarray(idx, dtype=np.int64)
    grid = NO_GRID if scene.walkable is None else scene.walkable.raster()
    return (_f64(scene.nbr_pos), _f64(scene.nbr_vel), np.ascontiguousarray(scene.nbr_valid, dtype=np.bool_), idx,
            share_on, _f64(scene.vehicles), np.ascontiguousarray(scene.veh_valid, dtype=np.bool_), *grid,
            scene.walkable is not None)


def enforce(old, proposed, scene, dt: float, vehicles: bool = False) -> np.ndarray:
    """:func:`sumo_crowd.crowd.constraints.enforce`, compiled."""
    npos, nvel, nvalid, idx, share_on, veh, valid, flat, nx, ny, ox, oy, inv, walk = pack(scene)
    return enforce_kernel(_f64(old), _f64(proposed), npos, nvel, nvalid, idx, share_on, veh, valid, bool(vehicles),
                          flat, nx, ny, ox, oy, inv, walk, float(dt), BODY_RADIUS, MAX_OVERLAP,
                          SEPARATION_TARGET, SEPARATION_SWEEPS)


def step(state, scene, dt: float, prm: np.ndarray, vehicles: bool, clear: bool) -> tuple[np.ndarray, np.ndarray]:
    """The social force step (``vehicles``: the vehicle terms; ``clear``: the vehicle limit), compiled ->
    (new positions, velocities)."""
    npos, nvel, nvalid, idx, share_on, veh, vvalid, flat, nx, ny, ox, oy, inv, walk = pack(scene)
    return step_kernel(_f64(state.pos), _f64(state.vel), _f64(state.goal), _f64(state.v0), npos, nvel, nvalid, idx,
                       share_on, veh, vvalid, bool(vehicles), bool(clear), flat, nx, ny, ox, oy, inv, walk, prm,
                       float(dt), BODY_RADIUS, MAX_OVERLAP, SEPARATION_TARGET, SEPARATION_SWEEPS)
