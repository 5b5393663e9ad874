"""UCT search with parallel single-step simulation (Eiffert et al., ICRA 2020).

One iteration:

1. **select** K nodes: K descents from the root by UCT, ``V = w/n_c + c * sqrt(ln n_p / n_c)``, with
   the visit count of every node on a descent incremented temporarily before the next descent, so the
   K spread over branches. A descent stops at the first node that still has an untried valid action
   (the action is reserved, so two descents never expand the same one) or at a leaf that cannot be
   expanded (terminal or at the depth limit; its stored reward is backed up again, as plain UCT does).
2. **expand** each selected node with a random untried valid action, the robot moved by
   :func:`unicycle_step`, and ONE batched ``predictor.step`` for all K new nodes;
3. **evaluate** each new node with SEF1/SEF2 (:mod:`planner.cost`), no rollouts; with a drivable map in
   the observation (and ``use_map``) also its terms (:mod:`planner.map_cost`): off-road nodes score 0
   and end their branch, as overlaps do;
4. **back up** the rewards along the paths (one scatter-add).

Vectorised selection: the K descents are done level by level. At a node reached by m descents the
first ``min(m, untried)`` stop there; the others pick children greedily under the temporary visit
increments. Because ``w/(n+k) + c*sqrt(L/(n+k))`` decreases in k (rewards lie in [0, 1]), those greedy
picks are exactly the m largest entries of the (children x k) table, found with one partition for all
the nodes of a level (a stable sort only when values tie at the cut). The one approximation: within a batch the parent's ``ln n_p`` uses its visit count
before the batch (a sequential descent would see it grow by the earlier descents through it). With
K = 1 there is no batch and this is plain UCT.

Per-level work is kept small by data the tree maintains incrementally (:mod:`planner.mcts.tree`):
``avail`` (untried actions capped by progressive widening, refreshed along the backed-up paths) and
``kids`` (each node's children packed left in action order, so a level scores ``max #children``
columns, not all the actions).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from planner.cost import SEFS, AgentDiscs, CostWeights, RewardScale, evaluate
from planner.kinematics import unicycle_step
from planner.map_cost import MapWeights, RoadCost
from planner.mcts.tree import Tree
from planner.types import ActionSet, Gaussians, Observation, Predictor, RobotSpec

DEFAULT_C = math.sqrt(2.0) / 2.0


@dataclass(frozen=True)
class SearchConfig:
    k: int = 40
    """Nodes selected and expanded per iteration (one batched predictor call)."""
    c: float = DEFAULT_C
    max_depth: int = 20
    budget_ms: float | None = 300.0
    """Wall-clock budget per decision (including encoding); ignored when ``iterations`` is set."""
    iterations: int | None = None
    """Fixed number of iterations (deterministic given the seed)."""
    max_nodes: int = 60_000
    """Tree capacity under a wall-clock budget (the search stops early when full)."""
    sef: str = "sef1"
    weights: CostWeights = field(default_factory=CostWeights)
    normalise: bool = True
    """Min-max normalise the children's mean values per parent in V (sharpens small differences)."""
    virtual_loss: bool = True
    """Temporary visits also dilute w/n (a virtual reward of 0); False: only the exploration term."""
    widen: tuple[float, float] | None = (1.0, 0.5)
    """Progressive widening (a, b): a node with n visits gets at most ceil(a * n^b) children; None: plain UCT."""
    goal_norm: bool = True
    """Divide the goal weight by max(2 |R0 - G|, 1) so the goal term is ~1 per metre of progress."""
    use_map: bool = True
    """Use the observation's drivable map (planner/map_cost.py) when it has one; False: the paper's cost."""
    map_weights: MapWeights = field(default_factory=MapWeights)

    def __post_init__(self):
        if self.sef not in SEFS:
            raise ValueError(f"unknown sef {self.sef!r}; valid: {', '.join(SEFS)}")
        if self.k < 1:
            raise ValueError(f"k must be >= 1, got {self.k}")
        if self.max_depth < 1:
            raise ValueError(f"max_depth must be >= 1, got {self.max_depth}")
        if self.iterations is None and (self.budget_ms is None or self.budget_ms <= 0):
            raise ValueError("give a positive budget_ms or a number of iterations")
        if self.iterations is not None and self.iterations < 1:
            raise ValueError(f"iterations must be >= 1, got {self.iterations}")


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
    predictor_s: float = 0.0
    setup_s: float = 0.0
    """Encoding + pool set-up time (part of elapsed_s)."""


def _pick_counts(negf: np.ndarray, rem: np.ndarray, mm: int) -> np.ndarray:
    """(B, W) how many of row r's ``rem[r]`` smallest entries of ``negf`` (B, W, mm) lie in each column
    w, ties broken towards the lower (w, j) (what the sequential descents do).

    Fast path: each row's ``rem``-th smallest value t (one partition, then a sort of the ``mm`` smallest);
    if exactly ``rem`` entries are <= t the picks are those. Only with a tie at t: a stable argsort.
    """
    b, w, _ = negf.shape
    if w == 1:  # every row has one child: all its descents go there
        return rem[:, None].copy()
    flat = negf.reshape(b, w * mm)
    t = np.sort(np.partition(flat, mm - 1, axis=1)[:, :mm], axis=1)[np.arange(b), rem - 1]
    counts = np.count_nonzero(negf <= t[:, None, None], axis=2)
    if (counts.sum(axis=1) == rem).all():
        return counts
    picks = np.argsort(flat, axis=1, kind="stable")[:, :mm]
    take = np.arange(mm)[None, :] < rem[:, None]
    rows = np.nonzero(take)[0]
    return np.bincount(rows * w + (picks // mm)[take], minlength=b * w).reshape(b, w)


def select_batch(tree: Tree, k: int, c: float, normalise: bool = False, virtual_loss: bool = True):
    """K descents with temporary visit increments (see module doc).

    Returns (expand_nodes, expand_counts, revisit_leaves): nodes to expand and how many new children
    each gets, and the non-expandable leaves reached (one entry per descent). ``tree.avail`` (0 for
    terminal and depth-limited nodes; progressive widening applied) says how many children a node
    may still get.
    """
    exp_nodes, exp_counts, revisit = [], [], []
    kids, visits, vsum, n_children, avail = tree.kids, tree.visits, tree.value_sum, tree.n_children, tree.avail
    nodes = np.zeros(1, dtype=np.int64)
    m = np.array([k], dtype=np.int64)
    steps = np.arange(k, dtype=np.float64)  # the temporary visit increments j = 0..k-1
    while True:
        s = np.minimum(m, avail[nodes])
        if s.any():
            sel = s > 0
            exp_nodes.append(nodes[sel])
            exp_counts.append(s[sel])
            rem = m - s
            more = rem > 0
            if not more.any():
                break
            nodes, rem = nodes[more], rem[more]
        else:
            rem = m
        nch = n_children[nodes]
        leaf = nch == 0
        if leaf.any():
            revisit.append(np.repeat(nodes[leaf], rem[leaf]))
            if leaf.all():
                break
            go = ~leaf
            nodes, rem, nch = nodes[go], rem[go], nch[go]
        ch = kids[nodes, : nch.max()]  # (B, W) in action order; -1 gathers the sentinel
        n_c = visits[ch]
        w_c = vsum[ch]  # NaN for missing children (the sentinel's value): their scores come out NaN
        log_np = np.log(visits[nodes])[:, None]
        mm = int(rem.max())
        if normalise:
            q = w_c / n_c
            lo = np.fmin.reduce(q, axis=1, keepdims=True)  # NaN-ignoring: existing children only
            span = np.fmax.reduce(q, axis=1, keepdims=True) - lo
            span = np.where(span > 1e-9, span, np.inf)
        if mm == 1:  # one descent per node: plain argmax
            q = (q - lo) / span if normalise else w_c / n_c
            f = q + c * np.sqrt(log_np / n_c)
            f[ch < 0] = -np.inf
            nodes = ch[np.arange(len(nodes)), np.argmax(f, axis=1)]
            m = np.ones(len(nodes), dtype=np.int64)
            continue
        # -V(child, j) for the j-th descent into it: -(w/(n+j) - lo)/span - c*sqrt(ln n_p/(n+j)) (NaN for
        # missing children, which the picks skip), built from 2-D per-child terms in few (B, W, mm) passes
        inv = 1.0 / (n_c[:, :, None] + steps[:mm])  # (B, W, mm)
        negf = np.sqrt(inv) * (-c * np.sqrt(log_np))[:, :, None]
        if normalise:
            gain = np.where(span < np.inf, 1.0 / span, 0.0)  # (B, 1); span inf: all q equal -> 0
            if virtual_loss:
                negf += (lo * gain)[:, :, None]
                negf -= (w_c * gain)[:, :, None] * inv
            else:
                negf -= ((q - lo) * gain)[:, :, None]
        elif virtual_loss:
            negf -= w_c[:, :, None] * inv
        else:
            negf -= (w_c / n_c)[:, :, None]
        counts = _pick_counts(negf, rem, mm)
        hit = counts > 0
        nodes = ch[hit]
        m = counts[hit]
    cat = lambda xs: np.concatenate(xs) if xs else np.zeros(0, dtype=np.int64)  # noqa: E731
    return cat(exp_nodes), cat(exp_counts), cat(revisit)


@dataclass
class _Run:
    """Per-decision search state."""

    tree: Tree
    pool: object
    rng: np.random.Generator
    goal: np.ndarray
    goal_tolerance: float
    discs: AgentDiscs
    weights: CostWeights
    scale: RewardScale
    road: RoadCost | None = None  # drivable map terms (planner/map_cost.py); None: no map / map off
    predictor_s: float = 0.0
    setup_s: float = 0.0


class MCTS:
    """The search over one decision. Reuses its tree arrays across decisions when they fit."""

    def __init__(self, predictor: Predictor, config: SearchConfig, action_set: ActionSet, spec: RobotSpec):
        self.predictor = predictor
        self.config = config
        self.action_set = action_set
        self.spec = spec
        self.table = action_set.table  # (A, 2)
        # valid_mask as bounds on the current speed: v + acc within [0, v_max] (1e-9 tolerance)
        acc = self.table[:, 0]
        self._speed_lo = np.where(acc == 0.0, -np.inf, -1e-9 - acc)[None, :]
        self._speed_hi = np.where(acc == 0.0, np.inf, spec.v_max + 1e-9 - acc)[None, :]
        self._acc, self._yaw = acc.copy(), self.table[:, 1].copy()
        self._cols = np.arange(len(acc))[None, :]
        self.tree: Tree | None = None
        self._pool = None
        self._pool_key = None
        # tree capacity under a wall-clock budget: adapted to what the previous decisions used, so the
        # predictor's pool (which may hold large hidden states per node) is not oversized
        first = 1 + config.k * int(math.ceil((config.budget_ms or 300.0) / 1.5))  # ~1.5 ms per iteration
        self._next_capacity = min(config.max_nodes, first)

    # -- helpers -------------------------------------------------------------------------------
    def valid_mask(self, speed: np.ndarray) -> np.ndarray:
        """(K, A) actions whose speed change is not cut by the [0, v_max] clip (accel 0 always valid)."""
        v = speed[:, None]
        return (v >= self._speed_lo) & (v <= self._speed_hi)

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
            capacity = 1 + cfg.k * cfg.iterations if cfg.iterations is not None else self._next_capacity
        n = obs.n_agents
        robot0 = np.asarray(obs.robot, dtype=float)
        goal = np.asarray(obs.goal, dtype=float)
        agent_pos = np.nan_to_num(np.asarray(obs.agent_pos, dtype=float)).reshape(n, 2)
        agent_vel = np.nan_to_num(np.asarray(obs.agent_vel, dtype=float)).reshape(n, 2)
        weights = cfg.weights
        if cfg.goal_norm:
            d0 = float(np.hypot(robot0[0] - goal[0], robot0[1] - goal[1]))
            weights = replace(weights, goal=weights.goal / max(2.0 * d0, 1.0))
        tree = self._tree_for(capacity, n)
        tree.reset(robot0, agent_pos, agent_vel, int(self.valid_mask(robot0[3:4]).sum()), widen=cfg.widen)
        root_state = self.predictor.root(obs)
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
            discs=AgentDiscs.from_agents(obs.agent_kind, obs.agent_size, obs.agent_heading),
            weights=weights,
            scale=RewardScale.from_root(robot0, goal, self.spec, self.action_set, cfg.max_depth, weights),
            road=RoadCost(obs.map, self.spec, robot0, cfg.map_weights) if cfg.use_map and obs.map is not None else None,
            setup_s=time.perf_counter() - t_setup,
        )
        return tree

    def select(self, k: int | None = None):
        """The next batch's selection (does not change the tree)."""
        cfg = self.config
        return select_batch(self._run.tree, cfg.k if k is None else k, cfg.c, cfg.normalise, cfg.virtual_loss)

    def iterate(self) -> int:
        """One iteration (select K, one batched predictor step, evaluate, back up); returns the nodes
        expanded, or -1 when nothing can be expanded any more (tree full or exhausted)."""
        run = self._run
        tree = run.tree
        k = min(self.config.k, tree.free)
        if k <= 0:
            return -1
        exp_nodes, exp_counts, revisit = self.select(k)
        if len(exp_nodes) == 0:  # every descent ended in a terminal or depth-limited leaf
            tree.backup(revisit, tree.reward[revisit])
            return 0 if self._expandable_left(tree) else -1
        run.predictor_s += self._expand(run, exp_nodes, exp_counts, revisit)
        return int(exp_counts.sum())

    def search(self, obs: Observation, rng: np.random.Generator, goal_tolerance: float = 0.5) -> SearchResult:
        """Plan one decision under the configured budget (wall clock includes the encoding)."""
        cfg = self.config
        t0 = time.perf_counter()
        self.start(obs, rng, goal_tolerance)
        iterations = expanded = 0
        t_first = time.perf_counter() - t0
        budget_s = None if cfg.iterations is not None else cfg.budget_ms / 1000.0
        while True:
            if cfg.iterations is not None:
                if iterations >= cfg.iterations:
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
        if cfg.iterations is None:
            tree = self._run.tree
            if tree.free < cfg.k:  # the tree filled up before the budget ran out: grow
                want = 2 * tree.capacity
            else:
                want = int(1.25 * tree.size) + 2 * cfg.k
            self._next_capacity = int(np.clip(want, 1 + 8 * cfg.k, max(cfg.max_nodes, 1 + 8 * cfg.k)))
        return self.result(iterations, expanded, time.perf_counter() - t0)

    def result(self, iterations: int, expanded: int, elapsed_s: float) -> SearchResult:
        tree = self._run.tree
        path = tree.principal_path()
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
            predictor_s=self._run.predictor_s,
            setup_s=self._run.setup_s,
        )

    def _expandable_left(self, tree: Tree) -> bool:
        n = tree.size
        return bool(((tree.untried[:n] > 0) & ~tree.terminal[:n] & (tree.depth[:n] < self.config.max_depth)).any())

    def _expand(self, run: "_Run", exp_nodes, exp_counts, revisit) -> float:
        cfg = self.config
        tree, pool, goal = run.tree, run.pool, run.goal
        # random untried valid actions, distinct per parent
        valid = self.valid_mask(tree.robot[exp_nodes, 3]) & (tree.children[exp_nodes] < 0)
        keys = np.where(valid, run.rng.random(valid.shape), 2.0)
        if not (exp_counts > 1).any():
            actions, parents = np.argmin(keys, axis=1), exp_nodes  # one child each (the common case)
        else:
            order = np.argsort(keys, axis=1)
            actions = order[self._cols < exp_counts[:, None]]
            parents = np.repeat(exp_nodes, exp_counts)
        tree.untried[exp_nodes] -= exp_counts

        now = tree.robot[parents]
        nxt = unicycle_step(now, self._acc[actions], self._yaw[actions], self.spec.dt, self.spec.v_max)
        ids = tree.add_children(parents, actions)
        tp = time.perf_counter()
        states, g = self.predictor.step(pool.read(tree.pool_id[parents]), now[:, :2], nxt[:, :2])
        pool.write(tree.pool_id[ids], states)
        tp = time.perf_counter() - tp
        # one conversion to contiguous float64 (a torch predictor hands out float32 views): every later
        # numpy op on them then runs without casts or strided reads
        f64 = np.float64
        g = Gaussians(np.asarray(g.mu, f64, order="C"), np.asarray(g.sigma, f64, order="C"), np.asarray(g.rho, f64, order="C"))

        depth = tree.depth[ids]
        ev = evaluate(
            nxt, goal, g, tree.agent_mu[parents], tree.agent_vel[parents], run.discs, self.spec, run.weights, cfg.sef,
            depth,
        )
        cost, blocked = ev.cost, ev.overlap
        if run.road is not None:  # --- drivable map (planner/map_cost.py): off-road scores like an overlap ---
            terms = run.road.terms(nxt)
            cost, blocked = cost + terms.cost, blocked | terms.offroad
        reward = run.scale.reward(cost, depth)
        reward[blocked] = 0.0
        at_goal = np.hypot(nxt[:, 0] - goal[0], nxt[:, 1] - goal[1]) <= run.goal_tolerance
        terminal = blocked | at_goal
        tree.robot[ids] = nxt
        tree.agent_mu[ids] = g.mu
        tree.agent_sigma[ids] = g.sigma
        tree.agent_rho[ids] = g.rho
        tree.agent_vel[ids] = ev.agent_vel
        tree.reward[ids] = reward
        tree.terminal[ids] = terminal
        n_valid = self.valid_mask(nxt[:, 3]).sum(axis=1)
        tree.untried[ids] = np.where(terminal | (depth >= cfg.max_depth), 0, n_valid)

        if len(revisit):
            tree.backup(np.concatenate([ids, revisit]), np.concatenate([reward, tree.reward[revisit]]))
        else:
            tree.backup(ids, reward)
        return tp
