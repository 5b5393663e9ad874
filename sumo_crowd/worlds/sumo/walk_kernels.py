"""Compiled (numba) bookkeeping of the reactive walkers' walks: every walker's progress along its
waypoints and its local goal, in one call (called by
:class:`sumo_crowd.worlds.sumo.pedestrians.SumoPedestrians`).

The waypoints of all walks seen in a run are stored end to end in one ``(M, 2)`` float64 array; each
walk is a row ``(start, count, next index)`` of an ``(S, 3)`` int64 table, whose index column the kernel
moves on. The walkable area comes as :meth:`planner.road.drivable.DrivableMap.raster` gives it.
"""

from __future__ import annotations

import math

import numpy as np

from planner.compiled import jit


@jit
def _clear(flat, nx, ny, ox, oy, inv, x, y):
    """Bilinear clearance at (x, y) (:meth:`DrivableMap.clearance_at`). The same lines as
    ``sumo_crowd.crowd.kernels._clear`` on purpose: a kernel calls only kernels of its own module
    (:mod:`planner.compiled`)."""
    fx = min(max((x - ox) * inv, 0.0), nx - 1.000001)
    fy = min(max((y - oy) * inv, 0.0), ny - 1.000001)
    j = int(fx)
    i = int(fy)
    tx = fx - j
    ty = fy - i
    k = i * nx + j
    c00, c01 = flat[k], flat[k + 1]
    c10, c11 = flat[k + nx], flat[k + nx + 1]
    top = c00 + (c01 - c00) * tx
    return top + (c10 + (c11 - c10) * tx - top) * ty


@jit
def line_clear(x0, y0, x1, y1, n, min_clear, flat, nx, ny, ox, oy, inv):
    """Whether every one of ``n`` evenly spaced points on the segment (x0, y0) -> (x1, y1) has clearance
    >= ``min_clear``."""
    for m in range(n):
        t = m / (n - 1)
        if not _clear(flat, nx, ny, ox, oy, inv, x0 + t * (x1 - x0), y0 + t * (y1 - y0)) >= min_clear:
            return False
    return True


@jit
def local_goals(pos, wp, walks, rows, reach, release, n, min_clear, flat, nx, ny, ox, oy, inv, has_walk):
    """Move each walker's next waypoint on past those it has reached -> (local goals (P, 2), done (P,),
    how many are done).

    A waypoint counts as reached when the walker is within ``reach`` of it or of the one after it. The
    local goal is the waypoint after next where there is one and the straight line there is walkable
    (:func:`line_clear`; never without a walkable area), else the next one. A walker whose next waypoint is its
    last and within ``release`` of it is done (its walk ends there). Walker j's walk is row ``rows[j]``
    of ``walks``; its index column is updated in place."""
    p = pos.shape[0]
    goal = np.empty((p, 2))
    done = np.zeros(p, np.bool_)
    n_done = 0
    for j in range(p):
        x, y = pos[j, 0], pos[j, 1]
        r = rows[j]
        s, last, i = walks[r, 0], walks[r, 1] - 1, walks[r, 2]
        while i < last and min(math.hypot(wp[s + i, 0] - x, wp[s + i, 1] - y),
                               math.hypot(wp[s + i + 1, 0] - x, wp[s + i + 1, 1] - y)) < reach:
            i += 1
        walks[r, 2] = i
        goal[j, 0], goal[j, 1] = wp[s + i, 0], wp[s + i, 1]
        if i == last:
            if math.hypot(goal[j, 0] - x, goal[j, 1] - y) < release:
                done[j] = True
                n_done += 1
        elif has_walk and line_clear(x, y, wp[s + i + 1, 0], wp[s + i + 1, 1], n, min_clear, flat, nx, ny, ox,
                                        oy, inv):
            goal[j, 0], goal[j, 1] = wp[s + i + 1, 0], wp[s + i + 1, 1]
    return goal, done, n_done


@jit
def patch_rows(pos, vel, heading, rows, src, new_pos, new_vel):
    """Frame rows ``rows`` take the model's positions and velocities (rows ``src`` of ``new_pos`` and
    ``new_vel``), in place, and the heading of their velocity where it is not zero (``math.atan2``)."""
    for m in range(rows.shape[0]):
        i, j = rows[m], src[m]
        vx, vy = new_vel[j, 0], new_vel[j, 1]
        pos[i, 0], pos[i, 1] = new_pos[j, 0], new_pos[j, 1]
        vel[i, 0], vel[i, 1] = vx, vy
        if vx != 0.0 or vy != 0.0:
            heading[i] = math.atan2(vy, vx)


@jit
def substeps(old, new, n):
    """(n, P, 2) the positions at sub-steps 1..n of a step from ``old`` to ``new``: linear, sub-step k at
    k / n of the way (``old + (new - old) * (k / n)``, as numpy computes it)."""
    out = np.empty((n, old.shape[0], 2))
    for k in range(1, n + 1):
        f = k / n
        for i in range(old.shape[0]):
            out[k - 1, i, 0] = old[i, 0] + (new[i, 0] - old[i, 0]) * f
            out[k - 1, i, 1] = old[i, 1] + (new[i, 1] - old[i, 1]) * f
    return out
