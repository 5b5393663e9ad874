import math
import time

import numpy as np
import pytest
from mcts_testkit import StaticPredictor, make_obs

from planner.cost import footprint_gaps, AgentDiscs
from planner.mcts.search import MCTS, SearchConfig, select_batch
from planner.types import ActionSet, RobotSpec

AS = ActionSet()
SPEC = RobotSpec()
YAW0 = 2  # index of yaw 0 in the default yaw list


def mcts(predictor=None, **kw):
    return MCTS(predictor or StaticPredictor(), SearchConfig(**kw), AS, SPEC)


def reference_select(tree, k, c, normalise, widen):
    """K sequential UCT descents with temporary visit increments (ln n_p frozen within the batch)."""
    pre = tree.visits.copy()
    vis = tree.visits.copy()
    untried = tree.untried.copy()
    nkids = tree.n_children.copy()
    exp, rev = [], []
    for _ in range(k):
        node = 0
        while True:
            vis[node] += 1
            avail = untried[node] if (not tree.terminal[node] and tree.depth[node] < tree.max_depth) else 0
            if widen is not None:
                avail = min(avail, max(math.ceil(widen[0] * pre[node] ** widen[1]) - nkids[node], 0))
            if avail > 0:
                untried[node] -= 1
                nkids[node] += 1
                exp.append(node)
                break
            kids = [int(x) for x in tree.children[node] if x >= 0]
            if not kids:
                rev.append(node)
                break
            best, best_v = None, -np.inf
            qpre = [tree.value_sum[x] / pre[x] for x in kids]
            lo, span = min(qpre), max(qpre) - min(qpre)
            for x in kids:
                q = tree.value_sum[x] / vis[x]
                if normalise:
                    q = (q - lo) / span if span > 1e-9 else 0.0
                v = q + c * math.sqrt(math.log(pre[node]) / vis[x])
                if v > best_v:
                    best, best_v = x, v
            node = best
    return sorted(exp), sorted(rev)


@pytest.mark.parametrize(
    "k,normalise,widen",
    [(1, False, None), (1, True, (1.0, 0.5)), (5, False, None), (7, True, (1.0, 0.5))],
)
def test_selection_matches_sequential_reference_uct(k, normalise, widen):
    obs = make_obs([(1.8, 0.2, 0, 0), (3.0, -1.0, 0, 0)], robot=(0, 0, 0, 1.0), goal=(8, 0))
    m = mcts(k=k, iterations=60, max_depth=6, normalise=normalise, widen=widen)
    m.start(obs, np.random.default_rng(1))
    tree = m._run.tree
    checked = 0
    for _ in range(60):
        before = tree.visits.copy()
        exp_nodes, counts, rev = m.select()
        assert (tree.visits == before).all()  # selection leaves the tree untouched
        ref_exp, ref_rev = reference_select(tree, k, m.config.c, normalise, widen)
        assert sorted(np.repeat(exp_nodes, counts).tolist()) == ref_exp
        assert sorted(rev.tolist()) == ref_rev
        checked += len(ref_exp)
        if m.iterate() < 0:
            break
    assert checked > 40 and tree.depth[: tree.size].max() >= 2


def test_batch_of_k_spreads_over_distinct_root_actions_and_calls_predictor_once():
    pred = StaticPredictor()
    m = mcts(pred, k=10, iterations=3, widen=None)
    m.start(make_obs(), np.random.default_rng(0))
    assert m.iterate() == 10
    tree = m._run.tree
    assert tree.n_children[0] == 10 and len(set(tree.action[1:11].tolist())) == 10
    assert pred.calls == [10]
    m.iterate()
    assert pred.calls == [10, 10]


def test_no_agents_heads_for_the_goal():
    m = mcts(k=20, iterations=150)
    res = m.search(make_obs(robot=(0, 0, 0, 1.0), goal=(20, 0)), np.random.default_rng(0))
    a = AS.action(res.action_index)
    assert abs(a.yaw) <= np.deg2rad(5.0) + 1e-9 and a.accel > 0
    # goal off to the left: the robot turns left first
    res = m.search(make_obs(robot=(0, 0, 0, 1.0), goal=(0, 20)), np.random.default_rng(0))
    assert AS.action(res.action_index).yaw > 0
    end = res.plan_states[-1]
    assert np.hypot(end[0], end[1] - 20) < 20 - 0.5


def test_agent_blocking_the_path_makes_the_robot_turn_away():
    obs = make_obs([(1.7, 0.0, 0, 0)], robot=(0, 0, 0, 1.0), goal=(20, 0))
    m = mcts(k=40, iterations=150)
    res = m.search(obs, np.random.default_rng(0))
    assert AS.action(res.action_index).index % len(AS.yaws) != YAW0
    # the plan never overlaps the pedestrian
    discs = AgentDiscs.from_agents(obs.agent_kind, obs.agent_size, obs.agent_heading)
    states = res.plan_states[1:]
    gaps = footprint_gaps(states, np.repeat(obs.agent_pos[None], len(states), 0), discs, SPEC)
    assert (gaps > 0).all() and len(states) >= 3
    # whereas going straight would have hit it
    straight = [np.array([0, 0, 0, 1.0])]
    for _ in range(3):
        s = straight[-1]
        straight.append(np.array([s[0] + 0.2, 0, 0, 1.0]))
    g = footprint_gaps(np.array(straight), np.repeat(obs.agent_pos[None], 4, 0), discs, SPEC)
    assert (g < 0).any()


def test_iteration_budget_is_exact_and_deterministic_per_seed():
    obs = make_obs([(3.0, 0.5, 0, 0), (4.0, -1.0, 0, 0)])
    a = mcts(k=8, iterations=37).search(obs, np.random.default_rng(5))
    b = mcts(k=8, iterations=37).search(obs, np.random.default_rng(5))
    assert a.iterations == 37 and 0 < a.nodes_expanded <= 37 * 8
    free = mcts(k=8, iterations=37, widen=None).search(make_obs(), np.random.default_rng(5))
    assert free.iterations == 37 and free.nodes_expanded == 37 * 8  # nothing terminal: K new nodes each
    assert a.action_index == b.action_index
    assert a.plan_actions.tolist() == b.plan_actions.tolist()
    np.testing.assert_array_equal(a.root_visits, b.root_visits)


def test_wall_clock_budget_is_respected():
    m = mcts(k=20, budget_ms=80.0, iterations=None)
    obs = make_obs([(3.0, 0.5, 0, 0)])
    m.search(obs, np.random.default_rng(0))  # warm-up
    t = time.perf_counter()
    res = m.search(obs, np.random.default_rng(0))
    wall = time.perf_counter() - t
    assert res.elapsed_s <= 0.08 * 1.5 + 0.03
    assert wall >= res.elapsed_s and res.iterations > 1
    # it uses the budget, unless the tree filled up first (a fast machine and a cheap test predictor):
    # then it stops early by design and the next decision gets a larger tree
    tree = m._run.tree
    assert res.elapsed_s >= 0.04 or tree.free < 20


def test_depth_limit_and_tree_capacity():
    m = mcts(k=10, iterations=80, max_depth=3)
    res = m.search(make_obs(), np.random.default_rng(0))
    tree = m._run.tree
    assert tree.depth[: tree.size].max() <= 3 and len(res.plan_actions) <= 3
    assert tree.size == 1 + res.nodes_expanded <= tree.capacity


def test_next_capacity_catches_up_after_a_full_tree_and_shrinks_gently():
    from planner.mcts.tree import Tree

    m = mcts(k=10, budget_ms=300.0)
    full = Tree(81, len(AS), 1, 8)
    full.size = 81  # filled up after 30 ms of the 300 ms budget: ten times the nodes would fit
    assert m.next_capacity(full, 0.03) >= 1.25 * 81 * 10
    assert m.next_capacity(full, 10.0) == 2 * 81  # a slow full decision still at least doubles
    big = Tree(4001, len(AS), 1, 8)
    big.size = 2  # one slow (preempted, compiling) iteration: halve, not shrink to 1.25 x 2 nodes
    assert m.next_capacity(big, 0.8) == 2000
    big.size = 3000
    assert m.next_capacity(big, 0.3) == int(1.25 * 3000) + 20


def test_overlapping_nodes_are_terminal_with_zero_reward():
    obs = make_obs([(1.34, 0.0, 0, 0)], robot=(0, 0, 0, 0.2))  # gap 0.04 m: accelerating overlaps
    m = mcts(k=25, iterations=1, widen=None)
    m.search(obs, np.random.default_rng(0))
    tree = m._run.tree
    kids = tree.children[0]
    assert (kids >= 0).all()
    straight = kids[AS.nearest(0.05, 0.0).index]
    assert tree.terminal[straight] and tree.reward[straight] == 0.0 and tree.untried[straight] == 0
    slow = kids[AS.nearest(-0.05, 0.0).index]  # moves 0.03 m: stays clear
    assert not tree.terminal[slow] and tree.untried[slow] > 0


def test_valid_actions_give_distinct_speeds_and_always_allow_a_stop():
    m = mcts(k=1, iterations=1)
    acc = AS.table[:, 0]  # speed changes -0.05, -0.01, 0, 0.01, 0.05
    mask = m.valid_mask(np.array([0.0, 0.03, 0.005, SPEC.v_max, SPEC.v_max - 0.03]))
    assert mask[0].tolist() == (acc >= 0).tolist()  # standing: no braking
    assert mask[1].tolist() == [True] * len(acc)  # -0.05 stops (clipped), -0.01 leaves 0.02: distinct
    assert mask[2].tolist() == (acc >= -0.01).tolist()  # -0.01 already stops: -0.05 would repeat it
    assert mask[3].tolist() == (acc <= 0).tolist()
    assert mask[4].tolist() == [True] * len(acc)


def test_bad_config_is_rejected():
    with pytest.raises(ValueError):
        SearchConfig(k=0)
    with pytest.raises(ValueError):
        SearchConfig(iterations=None, budget_ms=None)


@pytest.mark.parametrize("widen", [None, (1.0, 0.5)])
def test_incremental_tree_data_matches_recomputation(widen):
    """avail (widening cap) and the packed kids rows, kept up to date incrementally, equal what a
    from-scratch recomputation over the grown tree gives."""
    obs = make_obs([(2.5, 0.4, 0, 0), (4.0, -1.0, 0, 0)], robot=(0, 0, 0, 1.0), goal=(10, 0))
    m = mcts(k=12, iterations=40, max_depth=5, widen=widen)
    m.search(obs, np.random.default_rng(3))
    tree = m._run.tree
    n = tree.size
    for i in range(n):
        kids = [int(x) for x in tree.children[i] if x >= 0]
        assert tree.kids[i, : len(kids)].tolist() == kids and (tree.kids[i, len(kids) :] == -1).all()
        assert tree.n_children[i] == len(kids)
        want = tree.untried[i]
        if widen is not None:
            want = min(want, max(math.ceil(widen[0] * tree.visits[i] ** widen[1]) - len(kids), 0))
        assert tree.avail[i] == want
    assert tree.depth[:n].max() >= 3


def test_pick_counts_equal_a_stable_sort_of_the_table_including_ties():
    from planner.mcts.select import _pick_counts

    rng = np.random.default_rng(0)
    for trial in range(200):
        b, w, mm = int(rng.integers(1, 5)), int(rng.integers(1, 6)), int(rng.integers(2, 7))
        # per column non-decreasing in j (as -V is); few distinct values so ties are common
        negf = np.sort(rng.integers(0, 4 if trial % 2 else 1000, size=(b, w, mm)).astype(float), axis=2)
        negf[:, w // 2 + 1 :, :] = np.inf if trial % 3 else np.nan  # missing children
        rem = rng.integers(1, mm + 1, size=b)
        got = _pick_counts(negf, rem, mm)
        key = np.nan_to_num(negf.reshape(b, w * mm), nan=np.inf)
        for r in range(b):
            picks = np.argsort(key[r], kind="stable")[: rem[r]] // mm
            assert got[r].tolist() == np.bincount(picks, minlength=w).tolist()


@pytest.mark.parametrize("normalise,widen", [(True, (1.0, 0.5)), (False, None)])
def test_selection_of_40_matches_sequential_reference_uct(normalise, widen):
    """K = 40 (the default): many descents per node, so the (children x j) picks and their ties matter."""
    obs = make_obs([(2.0, 0.3, 0, 0), (3.5, -0.8, 0, 0), (5.0, 0.0, 0, 0)], robot=(0, 0, 0, 1.0), goal=(8, 0))
    m = mcts(k=40, iterations=25, max_depth=5, normalise=normalise, widen=widen)
    m.start(obs, np.random.default_rng(2))
    tree = m._run.tree
    for _ in range(25):
        exp_nodes, counts, rev = m.select()
        ref_exp, ref_rev = reference_select(tree, 40, m.config.c, normalise, widen)
        assert sorted(np.repeat(exp_nodes, counts).tolist()) == ref_exp
        assert sorted(rev.tolist()) == ref_rev
        if m.iterate() < 0:
            break
    assert tree.size > 200 and tree.depth[: tree.size].max() >= 3
