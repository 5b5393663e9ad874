"""Compiled (numba) versions of the tree's work: selection, expansion's choice of actions, the tree
bookkeeping and backup. They reproduce the numpy reference (:mod:`planner.mcts.select`,
:class:`planner.mcts.tree.Tree`, :meth:`planner.mcts.search.MCTS._expand`) step for step, in the same
order, so both engines grow the same tree for the same seed (``tests/planner/test_mcts_engines.py``).

What "the same" rests on:

* **Selection** walks the K descents level by level like :func:`planner.mcts.select.select_batch`,
  frontier nodes in the same order, and scores children with the same floating-point expressions (the
  table path ``-V(child, j)`` when some node of the level takes several descents, the plain argmax path
  when none does). The ``rem`` smallest ``-V`` entries of a node's (children x j) table are taken by a
  greedy merge of the columns (each column is non-decreasing in j), ties to the lower column: the
  order a stable sort gives. ``ln n_p`` is read from a table filled by ``np.log`` (:func:`log_table`),
  because numpy's vectorised log and the C library's differ in the last bit for some integers.
* **Backup** adds along the paths leaf by leaf, root first: the order of ``np.add.at``, so the sums are
  bit-identical.
* **Expansion** takes the random numbers drawn by the caller (the same ``rng.random((K, A))`` draw as
  the reference) and picks the lowest keys in ascending order (the order of ``np.argsort``).
"""

from __future__ import annotations

import math

import numpy as np

from planner.compiled import jit


def log_table(n: int) -> np.ndarray:
    """``np.log(v)`` for v = 0..n-1 (v = 0 gives -inf; never read)."""
    with np.errstate(divide="ignore"):
        return np.log(np.arange(n, dtype=np.float64))


@jit
def _neg_score(w, n, j, log_np, c, normalise, virtual_loss, lo, gain, q):
    """-V of a child with value sum ``w``, ``n`` visits, at its j-th temporary visit (the expression
    order of :func:`planner.mcts.select.select_batch`'s table path)."""
    inv = 1.0 / (n + j)
    negf = math.sqrt(inv) * (-c * math.sqrt(log_np))
    if normalise:
        if virtual_loss:
            negf = negf + lo * gain
            negf = negf - (w * gain) * inv
        else:
            negf = negf - (q - lo) * gain
    elif virtual_loss:
        negf = negf - w * inv
    else:
        negf = negf - w / n
    return negf


def work_buffers(k: int, n_actions: int) -> tuple[np.ndarray, np.ndarray]:
    """Scratch space of the kernels for batches of up to ``k`` nodes: (int64 (8, W), float64 (2, W)),
    W = max(k, n_actions)."""
    w = max(int(k), int(n_actions))
    return np.zeros((8, w), np.int64), np.zeros((2, w), np.float64)


@jit
def select_kernel(kids, visits, vsum, n_children, avail, log_v, k, c, normalise, virtual_loss, ibuf, fbuf):
    """K descents (see :func:`planner.mcts.select.select_batch`) into the work buffers (:func:`work_buffers`):
    ``ibuf[0, :n_exp]`` the nodes to expand, ``ibuf[1, :n_exp]`` how many children each, ``ibuf[2,
    :n_rev]`` the revisited leaves. Returns (n_exp, n_rev)."""
    exp_nodes, exp_counts, revisit = ibuf[0], ibuf[1], ibuf[2]
    cur, cur_m, nxt, nxt_m, ptr = ibuf[3], ibuf[4], ibuf[5], ibuf[6], ibuf[7]
    qs = fbuf[0]
    n_exp = 0
    n_rev = 0
    cur[0] = 0
    cur_m[0] = k
    n_cur = 1
    while n_cur > 0:
        # stops: the first min(m, avail) descents into a node expand it; leaves are revisited
        n_go = 0
        mm = 0
        for i in range(n_cur):
            node = cur[i]
            m = cur_m[i]
            s = min(m, avail[node])
            if s > 0:
                exp_nodes[n_exp] = node
                exp_counts[n_exp] = s
                n_exp += 1
            rem = m - s
            if rem > 0:
                cur[n_go] = node
                cur_m[n_go] = rem
                n_go += 1
        n_keep = 0
        for i in range(n_go):
            node = cur[i]
            rem = cur_m[i]
            if n_children[node] == 0:
                for _ in range(rem):
                    revisit[n_rev] = node
                    n_rev += 1
            else:
                cur[n_keep] = node
                cur_m[n_keep] = rem
                n_keep += 1
                mm = max(mm, rem)
        # the others pick children: the rem largest V(child, j) of each node
        n_nxt = 0
        for i in range(n_keep):
            node = cur[i]
            rem = cur_m[i]
            nch = n_children[node]
            log_np = log_v[int(visits[node])]
            lo = np.inf
            hi = -np.inf
            for w in range(nch):
                ch = kids[node, w]
                qs[w] = vsum[ch] / visits[ch]
                lo = min(lo, qs[w])
                hi = max(hi, qs[w])
            span = hi - lo
            if not span > 1e-9:
                span = np.inf
            gain = 1.0 / span if span < np.inf else 0.0
            heads = fbuf[1]  # each column's next -V(child, j): the merge compares heads only
            for w in range(nch):
                ptr[w] = 0
                ch = kids[node, w]
                if mm == 1:  # one descent per node in this level: plain argmax of V
                    q = (qs[w] - lo) / span if normalise else vsum[ch] / visits[ch]
                    heads[w] = -(q + c * math.sqrt(log_np / visits[ch]))
                else:
                    heads[w] = _neg_score(vsum[ch], visits[ch], 0.0, log_np, c, normalise, virtual_loss, lo, gain, qs[w])
            for _ in range(rem):
                best = 0
                for w in range(1, nch):
                    if heads[w] < heads[best]:
                        best = w
                ptr[best] += 1
                if mm > 1:
                    ch = kids[node, best]
                    heads[best] = _neg_score(vsum[ch], visits[ch], float(ptr[best]), log_np, c, normalise, virtual_loss,
                                             lo, gain, qs[best])
            for w in range(nch):
                if ptr[w] > 0:
                    nxt[n_nxt] = kids[node, w]
                    nxt_m[n_nxt] = ptr[w]
                    n_nxt += 1
        for i in range(n_nxt):
            cur[i] = nxt[i]
            cur_m[i] = nxt_m[i]
        n_cur = n_nxt
    return n_exp, n_rev


@jit
def _refresh_avail(node, untried, visits, n_children, avail, widen_on, widen_a, widen_b):
    u = untried[node]
    if widen_on:
        v = visits[node]
        p = math.sqrt(v) if widen_b == 0.5 else v**widen_b
        allowed = np.int64(math.ceil(widen_a * p)) - n_children[node]
        u = min(u, max(allowed, 0))
    avail[node] = u


@jit
def backup_kernel(leaves, rewards, ancestors, visits, vsum, untried, n_children, avail, widen_on, widen_a, widen_b):
    """:meth:`Tree.backup`: one visit and ``rewards[j]`` on every node of the path root..leaves[j], in
    the order of ``np.add.at``; then ``avail`` on those paths (progressive widening ``(widen_a,
    widen_b)`` when ``widen_on``)."""
    depth = ancestors.shape[1]
    for j in range(len(leaves)):
        leaf = leaves[j]
        r = rewards[j]
        for d in range(depth):
            node = ancestors[leaf, d]
            if node < 0:
                break
            visits[node] += 1.0
            vsum[node] += r
    for j in range(len(leaves)):
        leaf = leaves[j]
        for d in range(depth):
            node = ancestors[leaf, d]
            if node < 0:
                break
            _refresh_avail(node, untried, visits, n_children, avail, widen_on, widen_a, widen_b)


@jit
def _add_children(size, total, parents, actions, ids, parent, action, depth, children, kids, n_children, ancestors,
                  visits, vsum, terminal):
    """:meth:`Tree.add_children` of ``parents[:total]``, ``actions[:total]`` (the caller checked the
    capacity); the new ids go to ``ids[:total]``."""
    n_act = children.shape[1]
    for i in range(total):
        p = parents[i]
        node = size + i
        ids[i] = node
        parent[node] = p
        action[node] = actions[i]
        d = depth[p] + 1
        depth[node] = d
        children[p, actions[i]] = node
        n_children[p] += 1
        n_children[node] = 0
        for c in range(ancestors.shape[1]):
            ancestors[node, c] = ancestors[p, c]
        ancestors[node, d] = node
        visits[node] = 0.0
        vsum[node] = 0.0
        terminal[node] = False
    for i in range(total):  # repack the parents' kids rows in action order
        p = parents[i]
        j = 0
        for a in range(n_act):
            if children[p, a] >= 0:
                kids[p, j] = children[p, a]
                j += 1
        for a in range(j, n_act):
            kids[p, a] = -1


@jit
def _wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@jit
def _prior_keys(robot, node, goal, keys, accels, yaws, a_idx, y_idx, v_max, decel, tol):
    """:meth:`planner.mcts.prior.GoalPrior.keys` for one node: ``keys`` holds the random draws (+inf for
    invalid actions) and gets the grid distances from the go-to-goal action added, times 0.5 on the
    draws."""
    dx = goal[0] - robot[node, 0]
    dy = goal[1] - robot[node, 1]
    err = _wrap(math.atan2(dy, dx) - robot[node, 2])
    iy = 0
    for y in range(len(yaws)):
        if abs(yaws[y] - err) < abs(yaws[iy] - err):
            iy = y
    dist = math.hypot(dx, dy)
    v = min(v_max, math.sqrt(2.0 * decel * max(dist - 0.5 * tol, 0.0)))
    v = v * max(math.cos(err), 0.0) ** 2
    dv = v - robot[node, 3]
    ia = 0
    for a in range(len(accels)):
        if abs(accels[a] - dv) < abs(accels[ia] - dv):
            ia = a
    for a in range(len(keys)):
        keys[a] = (abs(a_idx[a] - ia) + abs(y_idx[a] - iy)) + 0.5 * keys[a]


@jit
def expand_kernel(n_e, rnd, size, goal, use_prior, prior_f, accels, yaws, a_idx, y_idx, acc, yaw, speed_lo, speed_hi,
                  robot, untried, parent, action, depth, children, kids, n_children, ancestors, visits, vsum, terminal,
                  dt, v_max, ibuf, fbuf, states):
    """Expansion up to the predictor call (:meth:`MCTS._expand`) of the ``n_e`` nodes ``ibuf[0]`` (with
    ``ibuf[1]`` children each, as :func:`select_kernel` left them): each node's untried valid actions
    ranked (prior keys or ``rnd``), the lowest taken, the robot moved one unicycle step, the children
    allocated. ``prior_f`` = (v_max, decel, goal tolerance) of :class:`GoalPrior`. Writes the parents,
    actions and new ids to ``ibuf[3:6, :total]`` and the robot states before / after to ``states[0:2,
    :total]`` (``states`` (2, K, 4)); returns ``total``."""
    exp_nodes, exp_counts = ibuf[0], ibuf[1]
    parents, actions, ids = ibuf[3], ibuf[4], ibuf[5]
    keys = fbuf[1]
    n_act = children.shape[1]
    total = 0
    for i in range(n_e):
        node = exp_nodes[i]
        v = robot[node, 3]
        for a in range(n_act):
            valid = (v > speed_lo[a]) and (v < speed_hi[a]) and (children[node, a] < 0)
            keys[a] = rnd[i, a] if valid else (np.inf if use_prior else 2.0)
        if use_prior:
            _prior_keys(robot, node, goal, keys, accels, yaws, a_idx, y_idx, prior_f[0], prior_f[1], prior_f[2])
        for _ in range(exp_counts[i]):  # the lowest keys, ascending (first minimum on ties)
            best = 0
            for a in range(1, n_act):
                if keys[a] < keys[best]:
                    best = a
            parents[total] = node
            actions[total] = best
            keys[best] = np.inf
            total += 1
        untried[node] -= exp_counts[i]
    for i in range(total):
        for c in range(4):
            states[0, i, c] = robot[parents[i], c]
        h = _wrap(states[0, i, 2] + yaw[actions[i]])
        s = min(max(states[0, i, 3] + acc[actions[i]], 0.0), v_max)
        states[1, i, 0] = states[0, i, 0] + s * dt * math.cos(h)
        states[1, i, 1] = states[0, i, 1] + s * dt * math.sin(h)
        states[1, i, 2] = h
        states[1, i, 3] = s
    _add_children(size, total, parents, actions, ids, parent, action, depth, children, kids, n_children, ancestors,
                  visits, vsum, terminal)
    return total
