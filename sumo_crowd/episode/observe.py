"""Frames (every agent, from the simulator) -> planner Observations (agents within sensing range).

History buffers are kept for *every* agent the simulator reports, sensed or not, so an agent that
leaves the sensing range and comes back still has its full recent past. Storage is one ring buffer
``(capacity, 2H, 2)`` shared by all agents (a dict maps agent id -> row); each step writes one column,
so the cost per step is a few numpy operations whatever the history length or number of agents.
When the set of agents changes, the rows are re-laid out in frame order (absent agents after), so
the steps in between read and write plain slices (no per-agent Python work, no fancy indexing).
"""

from __future__ import annotations

import math

import numpy as np

from planner.types import DEFAULT_HISTORY, Observation, RobotSpec, fast_observation
from sumo_crowd.episode.observe_kernels import sense_kernel


class Observer:
    """Turns a stream of :class:`~sumo_crowd.worlds.base.Frame` into :class:`~planner.types.Observation`.

    Built once per episode with what is static in it (the robot's ``goal``, its ``robot_spec`` and the
    ``drivable`` map, all passed on in every Observation); :meth:`observe` once per control step, in
    order (every frame must be seen, including those where no planning happens, to keep histories).
    With no robot in the run (NaN robot state) every agent is "sensed". ``Frame.goal`` (privileged,
    where the world knows it) becomes ``Observation.agent_goal`` for the sensed agents.

    Storage: each sample is written twice, at ring column ``c`` and ``c + H`` of a ``2H``-wide
    buffer, so the last H samples, oldest first, are always the contiguous slice ``[c+1, c+H+1)``.
    """

    def __init__(self, sensing_radius: float, history: int = DEFAULT_HISTORY, capacity: int = 64, *,
                 goal=None, robot_spec: RobotSpec | None = None, drivable=None):
        if history < 1:
            raise ValueError("history must be >= 1")
        self.goal = None if goal is None else np.asarray(goal, dtype=float)
        self.robot_spec = robot_spec
        self.map = drivable
        """The episode's drivable map (``planner.road.drivable.DrivableMap`` or None), static per episode."""
        self.sensing_radius = float(sensing_radius)
        self._r2 = self.sensing_radius**2
        self.history = int(history)
        self._initial_capacity = max(1, int(capacity))
        self.reset()

    def reset(self) -> None:
        h = self.history
        self._slot: dict[str, int] = {}  # agent id -> buffer row
        self._row_ids: list[str] = []  # buffer row -> agent id
        self._buf = np.full((self._initial_capacity, 2 * h, 2), np.nan)
        self._robot_buf = np.full((2 * h, 2), np.nan)
        self._col = h - 1  # ring column of the latest sample (so the first window is all NaN but it)
        self._win = self._window()
        self._last_ids: tuple[str, ...] | None = None
        self._last_rows: np.ndarray = np.zeros(0, dtype=np.intp)
        self._sel = np.zeros(0, dtype=np.int64)  # sense_kernel's output buffer

    # -- internals ---------------------------------------------------------------------------
    def _rows_for(self, ids: tuple[str, ...]) -> np.ndarray:
        """Buffer rows of ``ids``. When the agent set changes the buffer is re-laid out so that the
        frame's agents are rows 0..n-1 in frame order (absent agents after them): every step until
        the next change then reads and writes plain slices, no fancy indexing."""
        if ids is self._last_ids or ids == self._last_ids:
            return self._last_rows
        slot, row_ids = self._slot, self._row_ids
        for agent_id in ids:
            if agent_id not in slot:
                slot[agent_id] = len(row_ids)
                row_ids.append(agent_id)
        used = len(row_ids)
        if used > self._buf.shape[0]:
            grown = np.full((max(used, 2 * self._buf.shape[0]), 2 * self.history, 2), np.nan)
            grown[: self._buf.shape[0]] = self._buf
            self._buf = grown
        n = len(ids)
        old = [slot[agent_id] for agent_id in ids]
        if old != list(range(n)):
            present = set(old)
            perm = old + [r for r in range(used) if r not in present]
            self._buf[:used] = self._buf[perm]
            self._row_ids = row_ids = [row_ids[r] for r in perm]
            self._slot = {agent_id: r for r, agent_id in enumerate(row_ids)}
        rows = np.arange(n, dtype=np.intp)
        self._last_ids, self._last_rows = ids, rows
        return rows

    def _window(self) -> slice:
        """Buffer columns of the last H samples, oldest first."""
        return slice(self._col + 1, self._col + 1 + self.history)

    # -- public --------------------------------------------------------------------------------
    def update(self, frame) -> np.ndarray:
        """Record one frame in the history buffers; returns the buffer rows of the frame's agents
        (always ``0..n-1``: see :meth:`_rows_for`)."""
        ids = frame.ids if type(frame.ids) is tuple else tuple(frame.ids)
        rows = self._rows_for(ids)
        h = self.history
        col = (self._col + 1) % h
        self._col = col
        self._win = slice(col + 1, col + 1 + h)
        both = slice(col, None, h)  # ring columns col and col + h (every sample is stored twice)
        buf = self._buf
        n = len(ids)
        if n:
            pos = frame.pos
            buf[:n, both] = (pos if type(pos) is np.ndarray else np.asarray(pos, dtype=float)).reshape(n, 1, 2)
        if len(self._row_ids) > n:  # agents seen before but absent now: a gap in their history
            buf[n : len(self._row_ids), both] = np.nan
        self._robot_buf[both] = frame.robot[:2]
        return rows

    def observe(self, frame, goal=None, robot_spec: RobotSpec | None = None) -> Observation:
        """Update the histories with ``frame`` and return what the robot senses (``goal`` and
        ``robot_spec``: the episode's, given at construction, unless given here)."""
        rows = self.update(frame)
        return self.observation(frame, goal, robot_spec, rows)

    def observation(self, frame, goal=None, robot_spec: RobotSpec | None = None, rows=None) -> Observation:
        """The Observation of the latest frame (already passed to :meth:`update`)."""
        if goal is None:
            goal = self.goal
        if robot_spec is None:
            robot_spec = self.robot_spec
        ids = frame.ids if type(frame.ids) is tuple else tuple(frame.ids)
        if rows is None:
            rows = self._rows_for(ids)
        robot = _copy(frame.robot, _F64)
        pos = frame.pos if type(frame.pos) is np.ndarray else np.asarray(frame.pos, dtype=float).reshape(-1, 2)
        window = self._win
        n = len(ids)
        rx, ry = float(robot[0]), float(robot[1])
        near = None
        fgoal = frame.goal  # privileged agent goals, where the world knows them
        if n and math.isfinite(rx) and math.isfinite(ry):
            sel = self._sel
            if sel.shape[0] < n:
                sel = self._sel = np.zeros(2 * n, dtype=np.int64)
            m = sense_kernel(pos if pos.dtype is _F64 and pos.flags.c_contiguous else np.ascontiguousarray(pos, _F64),
                             rx, ry, self._r2, sel)
            if m < n:
                near = sel[:m]
        if near is None:  # everyone sensed: the frame's arrays, copied (a planner never aliases the frame)
            agent_ids = ids
            kind, apos, vel = _copy(frame.kind, _I8), _copy(pos, _F64), _copy(frame.vel, _F64)
            heading, size = _copy(frame.heading, _F64), _copy(frame.size, _F64)
            if rows is self._last_rows:  # rows 0..n-1
                hist = self._buf[:n, window].copy()
            else:
                hist = self._buf[rows, window]
            agoal = None if fgoal is None else _copy(fgoal, _F64)
        else:
            sel = near  # the sensed agents' indices, in frame order
            agent_ids = tuple([ids[i] for i in sel.tolist()])
            kind, apos, vel = _take(frame.kind, sel, _I8), _take(pos, sel, _F64), _take(frame.vel, sel, _F64)
            heading, size = _take(frame.heading, sel, _F64), _take(frame.size, sel, _F64)
            # rows 0..n-1: rows[sel] == sel; take the rows whole, then the window (a view of the copy)
            hist = self._buf.take(sel if rows is self._last_rows else rows[sel], axis=0)[:, window]
            agoal = None if fgoal is None else _take(fgoal, sel, _F64)
        return fast_observation(
            t=float(frame.t),
            robot=robot,
            goal=_copy(goal, _F64),
            robot_history=self._robot_buf[window].copy(),
            agent_ids=agent_ids,
            agent_kind=kind if kind.ndim == 1 else kind.reshape(-1),
            agent_pos=apos if apos.ndim == 2 else apos.reshape(-1, 2),
            agent_vel=vel if vel.ndim == 2 else vel.reshape(-1, 2),
            agent_heading=heading if heading.ndim == 1 else heading.reshape(-1),
            agent_size=size if size.ndim == 2 else size.reshape(-1, 2),
            agent_history=hist,
            robot_spec=robot_spec if robot_spec is not None else _DEFAULT_SPEC,
            map=self.map,
            agent_goal=agoal if agoal is None or agoal.ndim == 2 else agoal.reshape(-1, 2),
        )

    def history_of(self, agent_id: str) -> np.ndarray:
        """(H, 2) oldest-first history of one agent (NaN rows where it was not reported)."""
        row = self._slot.get(agent_id)
        if row is None:
            return np.full((self.history, 2), np.nan)
        return self._buf[row, self._window()].copy()


_DEFAULT_SPEC = RobotSpec()
_F64, _I8 = np.dtype(np.float64), np.dtype(np.int8)


def _copy(a, dtype: np.dtype) -> np.ndarray:
    """A fresh array of ``a`` (``a.copy()`` when it already has the dtype: 3x cheaper than np.array)."""
    if type(a) is np.ndarray and a.dtype is dtype:
        return a.copy()
    return np.array(a, dtype=dtype)


def _take(a, sel: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """Rows ``sel`` of ``a``, a new array of ``dtype`` (``take`` is ~4x cheaper than ``a[sel]``)."""
    if type(a) is not np.ndarray or a.dtype is not dtype:
        a = np.asarray(a, dtype=dtype)
    return a.take(sel, axis=0)
