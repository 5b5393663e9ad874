"""Scoring of new nodes, step 3 of an iteration of :class:`planner.mcts.search.MCTS`: the terms of a
node's reward, set up once per decision (:func:`scoring_terms`), and the numpy engine's scoring of the K
nodes of one batch (:func:`score_nodes`; the compiled engine does the same in
:func:`planner.mcts.kernels_score.score_kernel`, and hands it the map, gap and route terms computed here).

K new robot states and their agents' predicted Gaussians become rewards and terminal flags, no rollouts:

* SEF1/SEF2 (:mod:`planner.cost`);
* with a drivable map in the observation (and ``use_map``) its terms (:mod:`planner.road.map_cost`, computed
  in numpy for the K new nodes and handed to either engine's scoring): off-road nodes score 0 and end
  their branch, as overlaps do, and the lane term adds to the node's cost;
* the optional gap-acceptance, route and stop-line terms (:mod:`planner.road.gap_cost`,
  :mod:`planner.road.route_cost`, :mod:`planner.road.junction_gap`; off by default, on in ``intersection-v0``) add to
  it the same way (:func:`extra_cost`);
* with ``ics``, the time-to-collision cost, and the braking test (:mod:`planner.safety.braking`): a node from
  which the robot could not brake without driving into a predicted agent scores like an overlap (graded,
  :data:`UNSAFE_SCALE`): the braking distance reaches beyond the tree's few steps; with
  ``junction_escape`` a node in a junction that can drive through it clear of the crossing cars is spared
  it (:func:`escapes`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.safety.braking import BrakingCheck, strongest_decel
from planner.cost import AgentDiscs, CostWeights, NodeTerm, RewardScale, evaluate
from planner.road.gap_cost import GapCost
from planner.road.junction_gap import JunctionGap
from planner.road.map_cost import RoadCost
from planner.mcts.config import SearchConfig
from planner.mcts.prior import GoalPrior
from planner.mcts.tree import Tree
from planner.road.route_cost import RouteCost
from planner.types import NO_FORECAST, ActionSet, Forecast, Gaussians, Observation, RobotSpec

UNSAFE_SCALE = 0.1
"""Reward factor of a node that fails the braking test (times exp(2 * gap), the gap negative)."""


@dataclass
class _Run:
    """Per-decision search state (:class:`planner.mcts.search.MCTS`), with its scoring terms."""

    tree: Tree
    pool: object
    rng: np.random.Generator
    goal: np.ndarray
    goal_tolerance: float
    discs: AgentDiscs
    weights: CostWeights
    scale: RewardScale
    prior: GoalPrior | None = None
    braking: BrakingCheck | None = None
    kind: np.ndarray | None = None
    road: RoadCost | None = None  # drivable map terms (planner/road/map_cost.py); None: no map / map off
    gap: GapCost | None = None  # gap acceptance (planner/road/gap_cost.py); None: off
    route: RouteCost | None = None  # keeping to the route's lanes (planner/road/route_cost.py); None: off
    junction: JunctionGap | None = None  # the stop line (planner/road/junction_gap.py); None: off or not here
    rollout: object = None  # the forecast's roll-out velocity (depth -> (K, N, 2)); None: none
    forecast: Forecast = NO_FORECAST  # what the predictor's root said of this decision
    predictor_s: float = 0.0
    setup_s: float = 0.0
    inherited: int = 0

    @property
    def terms(self) -> tuple[NodeTerm, ...]:
        """The decision's named cost terms that are on, in the order their costs are added."""
        return tuple(t for t in (self.gap, self.route, self.junction) if t is not None)


def scoring_terms(obs: Observation, cfg: SearchConfig, forecast: Forecast, spec: RobotSpec,
                  action_set: ActionSet, robot0: np.ndarray, goal: np.ndarray) -> dict:
    """The scoring fields of a decision's ``_Run`` (keyword arguments): the agents' footprints, the cost
    weights (goal weight normalised with ``goal_norm``), the reward scale, the braking test and the map,
    gap and route terms (None: off). ``forecast``: what the predictor's root said (its paths feed the
    gap and junction terms, its roll-out velocity the braking test)."""
    weights = cfg.weights
    if cfg.goal_norm:
        d0 = float(np.hypot(robot0[0] - goal[0], robot0[1] - goal[1]))
        weights = replace(weights, goal=weights.goal / max(2.0 * d0, 1.0))
    return dict(
        discs=AgentDiscs.from_agents(obs.agent_kind, obs.agent_size, obs.agent_heading),
        weights=weights,
        scale=RewardScale.from_root(robot0, goal, spec, action_set, cfg.max_depth, weights),
        kind=np.asarray(obs.agent_kind),
        braking=(cfg.braking or BrakingCheck(decel=strongest_decel(action_set.accels))) if cfg.ics else None,
        road=RoadCost(obs.map, spec, robot0, cfg.map_weights) if cfg.use_map and obs.map is not None else None,
        gap=(GapCost.for_decision(obs, forecast.paths, spec.dt, cfg.max_depth, cfg.gap_weight, cfg.gap_s,
                                  cfg.gap_reach) if cfg.gap_weight > 0 else None),
        route=(RouteCost(obs.map, robot0, goal, cfg.route_weight, cfg.route_deadband, cfg.junction_stop_weight,
                         cfg.junction_v_min)
               if (cfg.route_weight > 0 or cfg.junction_stop_weight > 0) and cfg.use_map and obs.map is not None
               else None),
        rollout=forecast.rollout,
        forecast=forecast,
        junction=(JunctionGap.for_decision(obs, forecast.paths, spec, action_set, goal, cfg.junction_gap_weight,
                                           cfg.junction_gap_s, cfg.junction_decel,
                                           tree_reach=spec.v_max * spec.dt * cfg.max_depth,
                                           escape=cfg.junction_escape)
                  if (cfg.junction_gap_weight > 0 or cfg.junction_escape) and cfg.use_map else None),
    )


def extra_cost(run: _Run, nxt: np.ndarray, depth: np.ndarray):
    """The named terms of K new nodes (K,: gap, route, stop line; :class:`planner.cost.NodeTerm`), added to
    their cost; None when all are off."""
    terms = run.terms
    if not terms:
        return None
    out = np.zeros(len(nxt))
    for term in terms:
        out += term.cost(nxt, depth)
    return out


def escapes(run: _Run, nxt: np.ndarray, depth: np.ndarray):
    """(K,) the new nodes spared the braking test (driving through the junction), None when none can be."""
    return None if run.junction is None else run.junction.escapes(nxt, depth)


def score_nodes(run: _Run, cfg: SearchConfig, spec: RobotSpec, ids: np.ndarray, parents: np.ndarray,
                nxt: np.ndarray, g: Gaussians, n_valid: np.ndarray) -> np.ndarray:
    """Score the new nodes ``ids`` (children of ``parents``, robot states ``nxt`` (K, 4), the predictor's
    Gaussians ``g``, ``n_valid`` (K,) valid actions) and write them into ``run.tree`` (as
    :func:`~planner.mcts.kernels_score.score_kernel` does); returns their rewards (K,), to back up."""
    tree, goal = run.tree, run.goal
    # one conversion to contiguous float64 (a torch predictor hands out float32 views): every later
    # numpy op on them then runs without casts or strided reads
    f64 = np.float64
    g = Gaussians(np.asarray(g.mu, f64, order="C"), np.asarray(g.sigma, f64, order="C"), np.asarray(g.rho, f64, order="C"))

    depth = tree.depth[ids]
    ev = evaluate(
        nxt, goal, g, tree.agent_mu[parents], tree.agent_vel[parents], run.discs, spec, run.weights, cfg.sef,
        depth, cfg.sef2_accel_weight,
    )
    cost, blocked = ev.cost, ev.overlap
    if run.road is not None:  # --- drivable map (planner/road/map_cost.py): off-road scores like an overlap ---
        terms = run.road.terms(nxt)
        cost, blocked = cost + terms.cost, blocked | terms.offroad
    extra = extra_cost(run, nxt, depth)  # gap acceptance, route (planner/road/gap_cost.py, route_cost.py)
    if extra is not None:
        cost = cost + extra
    roll = run.rollout(depth) if run.rollout is not None else None  # roll-outs' agent velocity
    roll = ev.agent_vel if roll is None else roll
    if run.braking is not None and cfg.ttc_weight > 0.0:
        ttc = run.braking.time_to_collision(nxt, g.mu, roll, run.discs, spec)
        cost = cost + cfg.ttc_weight * (1.0 - ttc / run.braking.ttc_horizon)
    reward = run.scale.reward(cost, depth)
    reward[blocked] = 0.0
    at_goal = np.hypot(nxt[:, 0] - goal[0], nxt[:, 1] - goal[1]) <= run.goal_tolerance
    terminal = blocked | at_goal
    if run.braking is not None:
        fault = run.braking.fault_gap(nxt, g.mu, roll, run.discs, spec, run.kind)
        unsafe = fault < 0.0
        spared = escapes(run, nxt, depth)  # driving through the junction instead
        if spared is not None:
            unsafe &= ~spared
        # graded, not 0: when every state is unsafe (weak brakes, an agent close) the search must
        # still tell the less unsafe ones, where steering may yet find a way out, from the rest
        reward[unsafe] *= UNSAFE_SCALE * np.exp(2.0 * fault[unsafe])
        if cfg.ics_terminal:
            terminal = terminal | unsafe
    tree.robot[ids] = nxt
    tree.agent_mu[ids] = g.mu
    tree.agent_sigma[ids] = g.sigma
    tree.agent_rho[ids] = g.rho
    tree.agent_vel[ids] = ev.agent_vel
    tree.reward[ids] = reward
    tree.terminal[ids] = terminal
    tree.untried[ids] = np.where(terminal | (depth >= cfg.max_depth), 0, n_valid)
    return reward
