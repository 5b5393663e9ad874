"""A safety layer any unicycle planner can wear: the chosen action is executed only if its own step does
not drive or turn the robot's body into anyone and the robot can still stop afterwards without driving
into anyone (:mod:`planner.safety.braking`, agents at constant velocity from the observation).

When the planner's action fails the test, the filter substitutes the best *safe* action of the action
set: the one the planner valued most (when it reports per-action values, as the MCTS does in its
:class:`~planner.types.PlanInfo`, ``root_values``), else the one closest to its choice; when no action is
safe, the least unsafe one (largest margin-reduced gap), ties broken towards harder braking. Each verdict
travels with the returned action (``Action.info.safety_fired`` and ``.safety_reason``, summed per episode
by the world; also in ``last_info``).

What the filter reads of the wrapped planner is declared (:class:`planner.types.Planner`: ``action_kind``,
``use_map``, ``map_weights``, ``action_set``) or comes with its action's ``PlanInfo`` (root values, the
predictor's forecast, the junction term that spared actions the braking test).

With a drivable map in the observation (and unless the wrapped planner was told to ignore it,
``use_map=False``), an action that takes the body off the map (:class:`planner.road.map_cost.RoadCost`: closer
than the margin to the edge, or further off than the robot already is) is unsafe too: its gap is at most
``clearance - limit`` (< 0), so among unsafe actions the least off-road one is the least unsafe.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planner.safety.braking import BrakingCheck, strongest_decel
from planner.cost import AgentDiscs
from planner.kinematics import unicycle_step
from planner.road.map_cost import MapWeights, RoadCost
from planner.types import UNICYCLE, Action, Observation, PlanInfo, Planner, PlannerContext


class SafetyFilter(Planner):
    action_kind = UNICYCLE

    def __init__(self, planner: Planner, check: BrakingCheck | None = None, use_map: bool | None = None):
        if planner.action_kind != UNICYCLE:
            raise ValueError("SafetyFilter wraps unicycle planners only")
        self.inner = planner
        self.name = planner.name
        self._check_override = check
        self.check: BrakingCheck | None = check
        self.context: PlannerContext | None = None
        self.last_info: dict = {}
        self.fired = 0
        # follow the wrapped planner (an A/B without the map drops it here too)
        self.use_map = bool(planner.use_map if use_map is None else use_map)
        self.map_weights = planner.map_weights or MapWeights()

    @property
    def config(self):
        """The wrapped planner's configuration (an MCTS planner's ``PlannerConfig``)."""
        return self.inner.config

    @property
    def predictor(self):
        """The wrapped planner's predictor (MCTS planners)."""
        return self.inner.predictor

    def reset(self, context: PlannerContext, seed: int) -> None:
        self.inner.reset(context, seed)
        # the inner planner may plan over another action set than the world's (e.g. the paper's)
        context = replace(context, action_set=self.inner.action_set or context.action_set)
        self.context = context
        if self._check_override is None:
            self.check = BrakingCheck(decel=strongest_decel(context.action_set.accels))
        self.fired = 0
        self.last_info = {}

    def candidate_gaps(self, obs: Observation, info: PlanInfo | None = None) -> np.ndarray:
        """(A,) the braking test's margin-reduced gap after each action of the set (>= 0: safe), given
        what the planner said of this decision (``info``: its forecast and junction escape)."""
        info = info or _NO_INFO
        ctx = self.context
        spec = ctx.robot_spec
        table = ctx.action_set.table
        robot = np.asarray(obs.robot, dtype=float)
        nxt = unicycle_step(np.broadcast_to(robot, (len(table), 4)), table[:, 0], table[:, 1], spec.dt, spec.v_max)
        gaps = self._agent_gaps(obs, robot, nxt, info)
        junction = info.escape
        if junction is not None:  # driving through the junction, as the search saw it (planner/road/junction_gap.py)
            gaps = np.where(junction.escapes(nxt, np.ones(len(nxt))), np.maximum(gaps, 0.0), gaps)
        if self.use_map and obs.map is not None:  # off-road actions are unsafe (planner/road/map_cost.py)
            road = RoadCost(obs.map, spec, robot, self.map_weights)
            terms = road.terms(nxt)
            gaps = np.where(terms.offroad, np.minimum(gaps, terms.clearance - road.limit - 1e-9), gaps)
        return gaps

    def _agent_gaps(self, obs: Observation, robot: np.ndarray, nxt: np.ndarray, info: PlanInfo) -> np.ndarray:
        spec = self.context.robot_spec
        table = self.context.action_set.table
        n = obs.n_agents
        if n == 0:
            return np.full(len(table), np.inf)
        pos = np.nan_to_num(np.asarray(obs.agent_pos, dtype=float)).reshape(n, 2)
        vel = np.nan_to_num(np.asarray(obs.agent_vel, dtype=float)).reshape(n, 2)
        pos1, roll = pos + vel * spec.dt, vel  # where the agents are when the action's step ends; roll-out velocity
        lane = self._lane_rollout(n, info)
        if lane is not None:  # the planner's predictor follows the lanes: its step and roll-out velocity
            pos1, roll = lane
        a = len(table)
        discs = AgentDiscs.from_agents(obs.agent_kind, obs.agent_size, obs.agent_heading)
        braking = self.check.fault_gap(nxt, np.broadcast_to(pos1, (a, n, 2)), np.broadcast_to(roll, (a, n, 2)), discs,
                                       spec, obs.agent_kind)
        # the action's own step, turning in place too, against the agents held and walking on as observed
        sweep = self.check.sweep_gap(robot, nxt, pos, discs, spec, vel)
        return np.minimum(braking, sweep)

    @staticmethod
    def _lane_rollout(n: int, info: PlanInfo):
        """(positions after one step (N, 2), roll-out velocity (N, 2)) from the decision's forecast when
        the predictor gave paths and roll-outs (:class:`planner.predictors.lanes.LanePredictor` with
        ``rollout_s``) for its N agents; else None (constant velocity)."""
        paths, rollout = info.forecast.paths, info.forecast.rollout
        if paths is None or rollout is None or paths.ndim != 3 or paths.shape[1] != n:
            return None
        step = min(1, paths.shape[0] - 1)
        return paths[step], rollout(np.array([step]))[0]

    def plan(self, obs: Observation) -> Action:
        if self.context is None:
            self.reset(PlannerContext(goal=np.asarray(obs.goal), robot_spec=obs.robot_spec), 0)
        action = self.inner.plan(obs)
        plan = action.info or _NO_INFO
        info = dict(self.inner.last_info or {})
        actions = self.context.action_set
        chosen = action.index if action.index is not None else actions.nearest(action.accel, action.yaw).index
        gaps = self.candidate_gaps(obs, plan)
        info["safety_fired"] = False
        info["safety_reason"] = ""
        if gaps[chosen] >= 0.0:
            self.last_info = info
            return action.with_info(replace(plan, safety_fired=False, safety_reason=""))
        safe = np.nonzero(gaps >= 0.0)[0]
        if len(safe):
            pick = self._preferred(safe, chosen, plan)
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
        return actions.action(pick).with_info(replace(plan, safety_fired=True, safety_reason=reason))

    def _preferred(self, safe: np.ndarray, chosen: int, info: PlanInfo) -> int:
        """The safe action the planner valued most, else the one nearest its choice."""
        values = info.root_values
        visits = info.root_visits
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


_NO_INFO = PlanInfo()
