"""A safety layer any unicycle planner can wear: the chosen action is executed only if the robot can
still stop afterwards without driving into anyone (:mod:`planner.braking`, agents at constant velocity
from the observation).

When the planner's action fails the test, the filter substitutes the best *safe* action of the action
set: the one the planner valued most (when it reports per-action values, as the MCTS does in
``last_info["root_values"]``), else the one closest to its choice; when no action is safe, the least
unsafe one (largest margin-reduced gap), ties broken towards harder braking. Each override is counted:
``last_info["safety_fired"]`` (bool) and ``["safety_reason"]`` (str), summed per episode by the world.

With a drivable map in the observation (and unless the wrapped planner was told to ignore it,
``use_map=False``), an action that takes the body off the map (:class:`planner.map_cost.RoadCost`: closer
than the margin to the edge, or further off than the robot already is) is unsafe too: its gap is at most
``clearance - limit`` (< 0), so among unsafe actions the least off-road one is the least unsafe.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planner.braking import BrakingCheck, strongest_decel
from planner.cost import AgentDiscs
from planner.kinematics import unicycle_step
from planner.map_cost import MapWeights, RoadCost
from planner.types import UNICYCLE, Action, Observation, PlannerContext


class SafetyFilter:
    action_kind = UNICYCLE

    def __init__(self, planner, check: BrakingCheck | None = None, use_map: bool | None = None):
        if getattr(planner, "action_kind", UNICYCLE) != UNICYCLE:
            raise ValueError("SafetyFilter wraps unicycle planners only")
        self.inner = planner
        self.name = planner.name
        self._check_override = check
        self.check: BrakingCheck | None = check
        self.context: PlannerContext | None = None
        self.last_info: dict = {}
        self.fired = 0
        config = getattr(planner, "config", None)
        if use_map is None:  # follow the wrapped planner (an A/B without the map drops it here too)
            use_map = getattr(planner, "use_map", getattr(config, "use_map", True))
        self.use_map = bool(use_map)
        self.map_weights = getattr(config, "map_weights", None) or MapWeights()

    def __getattr__(self, name):
        """Everything else (``config``, ``predictor``, ...) is the wrapped planner's."""
        inner = self.__dict__.get("inner")
        if inner is None:
            raise AttributeError(name)
        return getattr(inner, name)

    def reset(self, context: PlannerContext, seed: int) -> None:
        self.inner.reset(context, seed)
        # the inner planner may plan over another action set than the world's (e.g. the paper's)
        context = replace(context, action_set=getattr(self.inner, "action_set", None) or context.action_set)
        self.context = context
        if self._check_override is None:
            self.check = BrakingCheck(decel=strongest_decel(context.action_set.accels))
        self.fired = 0
        self.last_info = {}

    def candidate_gaps(self, obs: Observation) -> np.ndarray:
        """(A,) the braking test's margin-reduced gap after each action of the set (>= 0: safe)."""
        ctx = self.context
        spec = ctx.robot_spec
        table = ctx.action_set.table
        robot = np.asarray(obs.robot, dtype=float)
        nxt = unicycle_step(np.broadcast_to(robot, (len(table), 4)), table[:, 0], table[:, 1], spec.dt, spec.v_max)
        gaps = self._agent_gaps(obs, nxt)
        junction = getattr(self.inner, "junction_escape", None)
        if junction is not None:  # driving through the junction, as the search saw it (planner/junction_gap.py)
            gaps = np.where(junction.escapes(nxt, np.ones(len(nxt))), np.maximum(gaps, 0.0), gaps)
        if self.use_map and obs.map is not None:  # off-road actions are unsafe (planner/map_cost.py)
            road = RoadCost(obs.map, spec, robot, self.map_weights)
            terms = road.terms(nxt)
            gaps = np.where(terms.offroad, np.minimum(gaps, terms.clearance - road.limit - 1e-9), gaps)
        return gaps

    def _agent_gaps(self, obs: Observation, nxt: np.ndarray) -> np.ndarray:
        spec = self.context.robot_spec
        table = self.context.action_set.table
        n = obs.n_agents
        if n == 0:
            return np.full(len(table), np.inf)
        pos = np.nan_to_num(np.asarray(obs.agent_pos, dtype=float)).reshape(n, 2)
        vel = np.nan_to_num(np.asarray(obs.agent_vel, dtype=float)).reshape(n, 2)
        pos1 = pos + vel * spec.dt  # where the agents are when the action's step ends
        lane = self._lane_rollout(n)
        if lane is not None:  # the planner's predictor follows the lanes: its step and roll-out velocity
            pos1, vel = lane
        a = len(table)
        discs = AgentDiscs.from_agents(obs.agent_kind, obs.agent_size, obs.agent_heading)
        return self.check.fault_gap(nxt, np.broadcast_to(pos1, (a, n, 2)), np.broadcast_to(vel, (a, n, 2)), discs, spec,
                                     obs.agent_kind)

    def _lane_rollout(self, n: int):
        """(positions after one step (N, 2), roll-out velocity (N, 2)) from the wrapped planner's predictor
        when it predicts along lanes with chord roll-outs (:class:`planner.predictors.lanes.LanePredictor`
        with ``rollout_s``) for this decision's N agents; else None (constant velocity)."""
        pred = getattr(self.inner, "predictor", None)
        paths = getattr(pred, "decision_paths", None)
        if paths is None or getattr(pred, "rollout_s", None) is None or paths.ndim != 3 or paths.shape[1] != n:
            return None
        step = min(1, paths.shape[0] - 1)
        return paths[step], pred.rollout_velocity(np.array([step]))[0]

    def plan(self, obs: Observation) -> Action:
        if self.context is None:
            self.reset(PlannerContext(goal=np.asarray(obs.goal), robot_spec=obs.robot_spec), 0)
        action = self.inner.plan(obs)
        info = dict(getattr(self.inner, "last_info", {}) or {})
        actions = self.context.action_set
        chosen = action.index if action.index is not None else actions.nearest(action.accel, action.yaw).index
        gaps = self.candidate_gaps(obs)
        info["safety_fired"] = False
        info["safety_reason"] = ""
        if gaps[chosen] >= 0.0:
            self.last_info = info
            return action
        safe = np.nonzero(gaps >= 0.0)[0]
        if len(safe):
            pick = self._preferred(safe, chosen, info)
            reason = f"action {chosen} unsafe (gap {gaps[chosen]:.2f} m): safe action {pick} instead"
        else:
            table = actions.table
            best = gaps.max()
            tied = np.nonzero(gaps >= best - 1e-9)[0]
            pick = int(tied[np.argmin(table[tied, 0])])  # hardest braking among the least unsafe
            reason = f"no safe action (best gap {best:.2f} m): least unsafe action {pick}"
        self.fired += 1
        info["safety_fired"] = True
        info["safety_reason"] = reason
        self.last_info = info
        return actions.action(pick)

    def _preferred(self, safe: np.ndarray, chosen: int, info: dict) -> int:
        """The safe action the planner valued most, else the one nearest its choice."""
        values = info.get("root_values")
        visits = info.get("root_visits")
        if values is not None and visits is not None:
            values, visits = np.asarray(values, dtype=float), np.asarray(visits, dtype=float)
            tried = safe[visits[safe] > 0]
            if len(tried):
                return int(tried[np.argmax(values[tried])])
        table = self.context.action_set.table
        span = np.ptp(table, axis=0)
        span = np.where(span > 0, span, 1.0)
        d = np.abs((table[safe] - table[chosen]) / span).sum(axis=1)
        return int(safe[np.argmin(d)])
