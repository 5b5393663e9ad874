"""Parallel selection of the MCTS (Eiffert et al.): K descents from the root by UCT,
``V = w/n_c + c * sqrt(ln n_p / n_c)``, with the visit count of every node on a descent incremented
temporarily before the next descent, so the K spread over branches.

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

import numpy as np

from planner.mcts.tree import Tree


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
