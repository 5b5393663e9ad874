"""UCT search with parallel single-step simulation (Eiffert et al., ICRA 2020).

One iteration:

1. **select** K nodes: K descents from the root by UCT, ``V = w/n_c + c * sqrt(ln n_p / n_c)``, with
   the visit count of every node on a descent incremented temporarily before the next descent, so the
   K spread over branches. A descent stops at the first node that still has an untried valid action
   (the action is reserved, so two descents never expand the same one) or at a leaf that cannot be
   expanded (terminal or at the depth limit; its stored reward is backed up again, as plain UCT does).
2. **expand** each selected node with an untried valid action (goal-directed first, :mod:`planner.mcts.prior`;
   at random with ``prior=False``, as in the paper), the robot moved by
   :func:`unicycle_step`, and ONE batched ``predictor.step`` for all K new nodes;
3. **evaluate** each new node (:mod:`planner.mcts.scoring`: SEF1/SEF2, the braking test, the drivable
   map's, gap-acceptance and route terms), no rollouts;
4. **back up** the rewards along the paths (one scatter-add).

Selection (the K descents, vectorised level by level) lives in :mod:`planner.mcts.select`; the settings
(:class:`SearchConfig`, re-exported here) in :mod:`planner.mcts.config`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from planner.kinematics import unicycle_step
from planner.mcts.config import NODE_AGENT_ROWS_MAX, SearchConfig  # the search's settings (also imported from here)
from planner.mcts.prior import GoalPrior
from planner.mcts.reuse import inheritance, replay
from planner.mcts.scoring import _Run, score_nodes, scoring_terms  # noqa: F401 - _Run re-exported
from planner.mcts.select import select_batch
from planner.mcts.tree import Tree
from planner.types import NO_FORECAST, ActionSet, Forecast, Observation, Predictor, RobotSpec, RootState


@dataclass
class SearchResult:
    action_index: int
    plan_actions: np.ndarray  # (L,) action indices of the principal path
    plan_states: np.ndarray  # (L + 1, 4) robot states, root first
    iterations: int
    nodes_expanded: int
    elapsed_s: float
    root_visits: np.ndarray  # (A,) visits of the root's children (0 when untried)
    root_values: np.ndarray  # (A,) mean values of the root's children
    plan_agent_mu: np.ndarray | None = None  # (L, N, 2) predicted agent means along the principal path
    plan_agent_sigma: np.ndarray | None = None  # (L, N, 2)
    predictor_s: float = 0.0
    setup_s: float = 0.0
    """Encoding + pool set-up time (part of elapsed_s)."""
    inherited_nodes: int = 0
    """Nodes replayed from the previous decision's tree (``reuse``; part of nodes_expanded)."""
    forecast: Forecast = NO_FORECAST
    """What the predictor's root said of this decision (its paths and roll-outs)."""
    escape: object = None
    """The decision's ``planner.road.junction_gap.JunctionGap`` when it spared nodes the braking test
    (``junction_escape``), else None."""


class MCTS:
    """The search over one decision. Reuses its tree arrays across decisions when they fit."""

    def __init__(self, predictor: Predictor, config: SearchConfig, action_set: ActionSet, spec: RobotSpec):
        self.predictor = predictor
        self.config = config
        self.action_set = action_set
        self.spec = spec
        self.table = action_set.table  # (A, 2)
        # valid_mask as bounds on the current speed: an action is valid unless the next milder speed change
        # of the same sign (or 0) already reaches the speed limit it would be clipped to (so no two children
        # of a node share a speed, and braking to a standstill is always possible)
        acc = self.table[:, 0]
        levels = np.unique(np.concatenate([acc, [0.0]]))
        milder_neg = np.array([levels[levels > a].min() if a < 0 else 0.0 for a in acc])
        milder_pos = np.array([levels[levels < a].max() if a > 0 else 0.0 for a in acc])
        self._speed_lo = np.where(acc < 0.0, 1e-9 - milder_neg, -np.inf)[None, :]  # v > -milder
        self._speed_hi = np.where(acc > 0.0, spec.v_max - 1e-9 - milder_pos, np.inf)[None, :]  # v < v_max - milder
        self._acc, self._yaw = acc.copy(), self.table[:, 1].copy()
        self._cols = np.arange(len(acc))[None, :]
        self.tree: Tree | None = None
        self._pool = None
        self._pool_key = None
        # tree capacity under a wall-clock budget: adapted to what the previous decisions used, so the
        # predictor's pool (which may hold large hidden states per node) is not oversized
        first = 1 + config.k * int(math.ceil((config.budget_ms or 300.0) / 1.5))  # ~1.5 ms per iteration
        self._next_capacity = min(config.max_nodes, first)
        self._last_t = None  # the previous decision's observation time (tree reuse)
        self._engine = None
        if config.engine == "numba":
            from planner.mcts.engine import CompiledEngine  # numba compiles (or loads its cache) on first use

            self._engine = CompiledEngine(self)

    # -- helpers -------------------------------------------------------------------------------
    def valid_mask(self, speed: np.ndarray) -> np.ndarray:
        """(K, A) actions whose speed change is not cut by the [0, v_max] clip (accel 0 always valid)."""
        v = speed[:, None]
        return (v > self._speed_lo) & (v < self._speed_hi)

    def iterations_capacity(self) -> int:
        """The tree of a fixed ``iterations`` budget: room for every iteration's K nodes, capped at
        ``max_nodes`` (the search stops early when the tree is full; SearchConfig.max_nodes)."""
        cfg = self.config
        return int(min(1 + cfg.k * cfg.iterations, max(cfg.max_nodes, 1 + 8 * cfg.k)))

    def _tree_for(self, capacity: int, n_agents: int) -> Tree:
        a, d = len(self.action_set), self.config.max_depth
        if self.tree is None or not self.tree.fits(capacity, a, n_agents, d):
            self.tree = Tree(capacity, a, n_agents, d)
        return self.tree

    # -- the search ----------------------------------------------------------------------------
    def start(self, obs: Observation, rng: np.random.Generator, goal_tolerance: float = 0.5, capacity: int | None = None) -> Tree:
        """Encode the observation and set up the root; :meth:`iterate` then grows the tree."""
        cfg = self.config
        t_setup = time.perf_counter()
        if capacity is None:
            capacity = self.iterations_capacity() if cfg.iterations is not None else self._next_capacity
        n = obs.n_agents
        capacity = min(capacity, max(1 + 8 * cfg.k, NODE_AGENT_ROWS_MAX // max(n, 1)))  # crowds: memory bound
        robot0 = np.asarray(obs.robot, dtype=float)
        goal = np.asarray(obs.goal, dtype=float)
        agent_pos = np.nan_to_num(np.asarray(obs.agent_pos, dtype=float)).reshape(n, 2)
        agent_vel = np.nan_to_num(np.asarray(obs.agent_vel, dtype=float)).reshape(n, 2)
        tree = self._tree_for(capacity, n)
        tree.reset(robot0, agent_pos, agent_vel, int(self.valid_mask(robot0[3:4]).sum()), widen=cfg.widen)
        root_state = self.predictor.root(obs)
        forecast = root_state.forecast if isinstance(root_state, RootState) else NO_FORECAST
        pool = self._pool
        if pool is not None and self._pool_key == (tree.capacity, n) and hasattr(pool, "reset"):
            pool.reset(root_state)  # reuse the preallocated pool (an optional StatePool extension)
        else:
            pool = self._pool = self.predictor.make_pool(tree.capacity, root_state)
            self._pool_key = (tree.capacity, n)
        self._run = _Run(
            tree=tree,
            pool=pool,
            rng=rng,
            goal=goal,
            goal_tolerance=float(goal_tolerance),
            prior=GoalPrior(self.action_set, self.spec, goal_tolerance) if cfg.prior else None,
            **scoring_terms(obs, cfg, forecast, self.spec, self.action_set, robot0, goal),
        )
        if self._engine is not None:
            self._engine.start(self._run)
        self._run.setup_s = time.perf_counter() - t_setup
        return tree

    def select(self, k: int | None = None):
        """The next batch's selection (does not change the tree)."""
        cfg = self.config
        k = cfg.k if k is None else k
        if self._engine is not None:
            return self._engine.select(self._run.tree, k, cfg.c, cfg.normalise, cfg.virtual_loss)
        return select_batch(self._run.tree, k, cfg.c, cfg.normalise, cfg.virtual_loss)

    def iterate(self) -> int:
        """One iteration (select K, one batched predictor step, evaluate, back up); returns the nodes
        expanded, or -1 when nothing can be expanded any more (tree full or exhausted)."""
        run = self._run
        tree = run.tree
        k = min(self.config.k, tree.free)
        if k <= 0:
            return -1
        if self._engine is not None:
            got = self._engine.iterate(run, k)
        else:
            exp_nodes, exp_counts, revisit = self.select(k)
            if len(exp_nodes) == 0:  # every descent ended in a terminal or depth-limited leaf
                tree.backup(revisit, tree.reward[revisit])
                got = 0
            else:
                run.predictor_s += self._expand(run, exp_nodes, exp_counts, revisit)
                got = int(exp_counts.sum())
        if got == 0:
            return 0 if self._expandable_left(tree) else -1
        return got

    def search(self, obs: Observation, rng: np.random.Generator, goal_tolerance: float = 0.5) -> SearchResult:
        """Plan one decision under the configured budget (wall clock includes the encoding)."""
        cfg = self.config
        t0 = time.perf_counter()
        inherit = inheritance(self, obs) if cfg.reuse else None
        self.start(obs, rng, goal_tolerance)
        iterations = expanded = charged = 0
        if inherit is not None and len(inherit):
            expanded, calls = replay(self, self._run, inherit, chunk=4 * cfg.k)
            charged = -(-expanded // cfg.k)  # what a fixed budget counts (SearchConfig.reuse_charge)
            if cfg.reuse_charge == "calls":
                charged = max(charged, calls)
        self._run.inherited = expanded
        self._last_t = obs.t
        t_first = time.perf_counter() - t0
        budget_s = None if cfg.iterations is not None else cfg.budget_ms / 1000.0
        while True:
            if cfg.iterations is not None:
                if iterations + charged >= cfg.iterations:
                    break
            elif iterations > 0:  # stop when one more (average) iteration would overrun the budget
                now = time.perf_counter() - t0
                if now + (now - t_first) / iterations >= budget_s:
                    break
            got = self.iterate()
            if got < 0:
                break
            expanded += got
            iterations += 1
        elapsed = time.perf_counter() - t0
        if cfg.iterations is None:
            self._next_capacity = self.next_capacity(self._run.tree, elapsed)
        return self.result(iterations, expanded, elapsed)

    def next_capacity(self, tree: Tree, elapsed_s: float) -> int:
        """The next wall-clock decision's tree capacity, from this one's (``elapsed_s``: its time).

        A tree that filled up before the budget ran out grows to what this decision's rate of nodes
        would fill in the whole budget, 25 % spare (at least double), so one full decision is enough to
        catch up after a slow one; otherwise the next holds 1.25x this decision's nodes, shrinking by at
        most half per decision (a decision cut short by a preempted iteration does not starve the next)."""
        cfg = self.config
        if tree.free < cfg.k:
            rate_fill = 1.25 * tree.size * (cfg.budget_ms / 1000.0) / max(elapsed_s, 1e-3)
            want = max(2 * tree.capacity, int(rate_fill) + 2 * cfg.k)
        else:
            want = max(int(1.25 * tree.size) + 2 * cfg.k, tree.capacity // 2)
        return int(np.clip(want, 1 + 8 * cfg.k, max(cfg.max_nodes, 1 + 8 * cfg.k)))

    def grow(self, run: "_Run", parents: np.ndarray, actions: np.ndarray) -> None:
        """Add, predict, score and back up the children (parents, actions) (untried already decremented)."""
        if self._engine is not None:
            self._engine.grow(run, parents, actions)
        else:
            run.predictor_s += self._grow(run, parents, actions, np.zeros(0, dtype=np.int64))

    def result(self, iterations: int, expanded: int, elapsed_s: float) -> SearchResult:
        tree = self._run.tree
        path = tree.principal_path(self.config.choose_share)
        kids = tree.children[0]
        root_visits = np.where(kids >= 0, tree.visits[np.maximum(kids, 0)], 0.0)
        root_values = np.where(kids >= 0, tree.mean_value(np.maximum(kids, 0)), 0.0)
        if len(path) > 1:
            first = int(tree.action[path[1]])
        else:  # no expansion happened: hold course
            first = self.action_set.nearest(0.0, 0.0).index
        return SearchResult(
            action_index=first,
            plan_actions=tree.action[path[1:]].copy(),
            plan_states=tree.robot[path].copy(),
            iterations=iterations,
            nodes_expanded=expanded,
            elapsed_s=elapsed_s,
            root_visits=root_visits,
            root_values=root_values,
            plan_agent_mu=tree.agent_mu[path[1:]].copy(),
            plan_agent_sigma=tree.agent_sigma[path[1:]].copy(),
            predictor_s=self._run.predictor_s,
            setup_s=self._run.setup_s,
            inherited_nodes=self._run.inherited,
            forecast=self._run.forecast,
            escape=self._run.junction if self._run.junction is not None and self._run.junction.escape else None,
        )

    def _expandable_left(self, tree: Tree) -> bool:
        n = tree.size
        return bool(((tree.untried[:n] > 0) & ~tree.terminal[:n] & (tree.depth[:n] < self.config.max_depth)).any())

    def _expand(self, run: "_Run", exp_nodes, exp_counts, revisit) -> float:
        tree, goal = run.tree, run.goal
        # untried valid actions, distinct per parent: goal-directed first (prior), else at random
        valid = self.valid_mask(tree.robot[exp_nodes, 3]) & (tree.children[exp_nodes] < 0)
        if run.prior is not None:
            keys = np.where(valid, run.prior.keys(tree.robot[exp_nodes], goal, run.rng), np.inf)
        else:
            keys = np.where(valid, run.rng.random(valid.shape), 2.0)
        if not (exp_counts > 1).any():
            actions, parents = np.argmin(keys, axis=1), exp_nodes  # one child each (the common case)
        else:
            order = np.argsort(keys, axis=1)
            actions = order[self._cols < exp_counts[:, None]]
            parents = np.repeat(exp_nodes, exp_counts)
        tree.untried[exp_nodes] -= exp_counts
        return self._grow(run, parents, actions, revisit)

    def _grow(self, run: "_Run", parents, actions, revisit) -> float:
        """Add the children (parents, actions) (untried already decremented), predict, score and back up
        them and the ``revisit`` leaves; returns the predictor's time (s)."""
        cfg = self.config
        tree, pool = run.tree, run.pool
        now = tree.robot[parents]
        nxt = unicycle_step(now, self._acc[actions], self._yaw[actions], self.spec.dt, self.spec.v_max)
        ids = tree.add_children(parents, actions)
        tp = time.perf_counter()
        states, g = self.predictor.step(pool.read(tree.pool_id[parents]), now[:, :2], nxt[:, :2])
        pool.write(tree.pool_id[ids], states)
        tp = time.perf_counter() - tp
        reward = score_nodes(run, cfg, self.spec, ids, parents, nxt, g, self.valid_mask(nxt[:, 3]).sum(axis=1))
        if len(revisit):
            tree.backup(np.concatenate([ids, revisit]), np.concatenate([reward, tree.reward[revisit]]))
        else:
            tree.backup(ids, reward)
        return tp
