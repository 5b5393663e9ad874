"""The Observer's range test, compiled (:mod:`sumo_crowd.episode.observe`).

At 10-20 agents a Python test per agent cost about 9 us per step, numpy's about as much in calls;
:func:`sense_kernel` takes under 1 us, with the same operations in the same order as before
(``(x - rx)^2 + (y - ry)^2 <= r^2``, no contraction), so the same agents are sensed.
"""

from __future__ import annotations

from planner.compiled import jit


@jit
def sense_kernel(pos, rx, ry, r2, sel):
    """Indices of the agents within ``sqrt(r2)`` of (rx, ry), in order, into ``sel``; returns their count."""
    m = 0
    for i in range(pos.shape[0]):
        dx = pos[i, 0] - rx
        dy = pos[i, 1] - ry
        if dx * dx + dy * dy <= r2:
            sel[m] = i
            m += 1
    return m
