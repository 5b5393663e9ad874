"""The search tree as a handful of preallocated numpy arrays (no per-node Python objects).

Node 0 is the root. A node's id is also its slot in the predictor's :class:`~planner.types.StatePool`
(``pool_id[i] == i``; kept as an array so a pool with another layout could be plugged in).

Per node ``i``:

* ``parent[i]`` (-1 for the root), ``action[i]`` (index into the action set, -1 for the root),
  ``depth[i]`` (root 0), ``children[i, a]`` (child id or -1 when action ``a`` is untried),
  ``kids[i, :n_children[i]]`` the same child ids packed to the left, still in action order (selection
  scores only ``max n_children`` columns, not all the actions);
* ``visits[i]``, ``value_sum[i]`` (sum of backed-up rewards), ``reward[i]`` (the node's own
  state evaluation), ``terminal[i]`` (goal reached or predicted overlap: never expanded);
* ``untried[i]``: number of valid actions not yet expanded (a reserved action counts as tried);
* ``avail[i]``: expansions allowed now, ``untried`` capped by progressive widening (``widen = (a, b)``:
  at most ``ceil(a * visits^b)`` children); kept up to date by :meth:`backup` (every node whose visits,
  children or untried actions change lies on a backed-up path), so selection reads it instead of
  recomputing it per level;
* ``robot[i]`` (4,) robot state ``[x, y, heading, speed]`` after the node's action;
* ``agent_mu[i]`` (N, 2), ``agent_sigma[i]`` (N, 2), ``agent_rho[i]`` (N,): predicted agent Gaussians
  at the node's time; ``agent_vel[i]`` (N, 2): the implied agent velocity (for SEF2's acceleration);
* ``ancestors[i]`` (max_depth + 1,): the node ids on the path root..i (``-1`` padded) so a backup is a
  single scatter-add, not a walk up the parents.

The arrays are reused across decisions when the capacity and agent count still fit
(:meth:`Tree.reset` only clears the prefix that was used).
"""

from __future__ import annotations

import numpy as np


class Tree:
    def __init__(self, capacity: int, n_actions: int, n_agents: int, max_depth: int, widen=None):
        if capacity < 1:
            raise ValueError(f"tree capacity must be >= 1, got {capacity}")
        self.capacity = int(capacity)
        self.n_actions = int(n_actions)
        self.n_agents = int(n_agents)
        self.max_depth = int(max_depth)
        c, a, n = self.capacity, self.n_actions, self.n_agents
        self.parent = np.full(c, -1, dtype=np.int64)
        self.action = np.full(c, -1, dtype=np.int64)
        self.children = np.full((c, a), -1, dtype=np.int64)
        self.kids = np.full((c, a), -1, dtype=np.int64)
        self._cols = np.arange(a, dtype=np.int64)[None, :]
        self._row_starts = np.arange(0, c * a, a, dtype=np.int64)[:, None]
        self.depth = np.zeros(c, dtype=np.int64)
        # one extra sentinel slot at the end (index -1 == capacity): kids[i, j] = -1 reads 1 visit and a NaN
        # value there, so selection gathers without masking first and NaN-ignoring reductions (fmin/fmax)
        # skip missing children; their scores are masked after
        self.visits = np.zeros(c + 1, dtype=np.float64)
        self.value_sum = np.zeros(c + 1, dtype=np.float64)
        self.visits[-1] = 1.0
        self.value_sum[-1] = np.nan
        self.reward = np.zeros(c, dtype=np.float64)
        self.terminal = np.zeros(c, dtype=bool)
        self.untried = np.zeros(c, dtype=np.int64)
        self.avail = np.zeros(c, dtype=np.int64)
        self.widen = widen
        self.n_children = np.zeros(c, dtype=np.int64)
        self.robot = np.zeros((c, 4), dtype=np.float64)
        self.agent_mu = np.zeros((c, n, 2), dtype=np.float64)
        self.agent_sigma = np.zeros((c, n, 2), dtype=np.float64)
        self.agent_rho = np.zeros((c, n), dtype=np.float64)
        self.agent_vel = np.zeros((c, n, 2), dtype=np.float64)
        self.ancestors = np.full((c, self.max_depth + 1), -1, dtype=np.int64)
        self.pool_id = np.arange(c, dtype=np.int64)
        self.size = 0

    def fits(self, capacity: int, n_actions: int, n_agents: int, max_depth: int) -> bool:
        """Whether these arrays serve a tree of this shape (``widen`` is set by :meth:`reset`)."""
        return (
            capacity <= self.capacity <= 2 * capacity
            and self.n_actions == n_actions
            and self.n_agents == n_agents
            and self.max_depth == max_depth
        )

    def reset(
        self,
        robot: np.ndarray,
        agent_pos: np.ndarray,
        agent_vel: np.ndarray,
        n_valid: int,
        reward: float = 0.5,
        widen=None,
    ) -> None:
        """Clear the used prefix and store the root (node 0) with one visit; ``widen`` as in the
        constructor (progressive widening of this search)."""
        self.widen = widen
        used = max(self.size, 1)
        self.children[:used] = -1  # kids needs no clearing: a node's row is written whole with its first child
        self.ancestors[:used] = -1
        self.size = 1
        self.parent[0] = -1
        self.action[0] = -1
        self.depth[0] = 0
        self.visits[0] = 1.0
        self.value_sum[0] = reward
        self.reward[0] = reward
        self.terminal[0] = False
        self.untried[0] = n_valid
        self.n_children[0] = 0
        self.robot[0] = robot
        self.agent_mu[0] = agent_pos
        self.agent_sigma[0] = 0.0
        self.agent_rho[0] = 0.0
        self.agent_vel[0] = agent_vel
        self.ancestors[0, 0] = 0
        self.refresh_avail(np.zeros(1, dtype=np.int64))

    def refresh_avail(self, nodes: np.ndarray) -> None:
        """Recompute ``avail`` for these nodes (duplicates allowed)."""
        u = self.untried[nodes]
        if self.widen is not None:
            a, b = self.widen
            v = self.visits[nodes]
            allowed = np.ceil(a * (np.sqrt(v) if b == 0.5 else v**b)).astype(np.int64) - self.n_children[nodes]
            u = np.minimum(u, np.maximum(allowed, 0))
        self.avail[nodes] = u

    @property
    def free(self) -> int:
        return self.capacity - self.size

    def add_children(self, parents: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Allocate one child per (parent, action) pair; returns the new node ids.

        Only the structure is written here (parent, action, depth, children, ancestors); the caller
        fills the states and evaluation.
        """
        k = len(parents)
        if k > self.free:
            raise IndexError(f"tree full: {k} new nodes requested, {self.free} free")
        ids = np.arange(self.size, self.size + k, dtype=np.int64)
        self.size += k
        self.parent[ids] = parents
        self.action[ids] = actions
        d = self.depth[parents] + 1
        self.depth[ids] = d
        self.children[parents, actions] = ids
        np.add.at(self.n_children, parents, 1)
        # repack the parents' kids rows (duplicate parents just write the same row twice): sorting each
        # row's action indices, untried ones keyed past the end, lists the children in action order
        rows = self.children[parents]
        a = self.n_actions
        order = np.sort(np.where(rows < 0, a, self._cols), axis=1)
        flat = np.minimum(order, a - 1) + self._row_starts[: len(parents)]
        self.kids[parents] = np.where(order < a, rows.ravel()[flat], -1)
        self.n_children[ids] = 0
        self.ancestors[ids] = self.ancestors[parents]
        self.ancestors[ids, d] = ids
        self.visits[ids] = 0.0
        self.value_sum[ids] = 0.0
        self.terminal[ids] = False
        return ids

    def backup(self, leaves: np.ndarray, rewards: np.ndarray) -> None:
        """Add one visit and ``rewards[j]`` to every node on the path root..leaves[j] (one scatter),
        then refresh ``avail`` on those paths."""
        anc = self.ancestors[leaves]  # (K, D+1)
        mask = anc >= 0
        nodes = anc[mask]
        np.add.at(self.visits, nodes, 1.0)
        np.add.at(self.value_sum, nodes, np.broadcast_to(rewards[:, None], anc.shape)[mask])
        self.refresh_avail(nodes)

    def path_to(self, node: int) -> np.ndarray:
        """Node ids root..node."""
        anc = self.ancestors[node]
        return anc[anc >= 0]

    def mean_value(self, nodes: np.ndarray) -> np.ndarray:
        v = self.visits[nodes]
        return np.where(v > 0, self.value_sum[nodes] / np.maximum(v, 1e-12), 0.0)

    def best_child(self, node: int, min_share: float | None = None) -> int:
        """The chosen child; -1 if none.

        ``min_share`` None: the most visited (ties: higher mean value, then lower action index), as UCT
        prescribes. A number: the highest mean value among the children with at least that share of the
        most visited child's visits (at least 2 visits); ties: more visits. The most visited child of a
        small tree mostly reflects the order of expansion, not its value.
        """
        kids = self.children[node]
        ids = kids[kids >= 0]
        if len(ids) == 0:
            return -1
        v = self.visits[ids]
        q = self.mean_value(ids)
        if min_share is not None:
            ok = v >= max(2.0, min_share * v.max())
            if ok.any():
                ids, v, q = ids[ok], v[ok], q[ok]
                return int(ids[np.lexsort((-v, -q))[0]])
        order = np.lexsort((-q, -v))  # primary: visits desc, secondary: value desc
        return int(ids[order[0]])

    def principal_path(self, min_share: float | None = None) -> np.ndarray:
        """Follow :meth:`best_child` from the root down to a leaf; returns node ids (root first)."""
        path = [0]
        while True:
            c = self.best_child(path[-1], min_share)
            if c < 0:
                return np.asarray(path, dtype=np.int64)
            path.append(c)
