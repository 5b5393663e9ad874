"""SEF2's weight on the predicted acceleration (``sef2_accel_weight``): U / gap * (1 + w |a|) in the numpy
reference and the compiled kernel alike, range-checked, and a declared planner option."""

import numpy as np
import pytest
from test_cost import SPEC, gauss, ped_discs
from test_mcts_engines import RECT, _pair, crowd

from planner.cost import evaluate
from planner.mcts.search import SearchConfig
from planner.options import PlannerError
from planner.registry import make_planner


def _braking_pedestrian():
    prev = np.array([[[2.0, 0.0]]])
    prev_vel = np.array([[[1.0, 0.0]]])
    mu = prev + np.array([[[0.1, 0.0]]])  # 0.5 m/s over dt 0.2 after 1 m/s: |a| = 2.5 m/s^2
    return np.zeros((1, 4)), gauss(mu, 0.2), prev, prev_vel


@pytest.mark.parametrize("w", [0.0, 0.3, 4.0])
def test_weight_scales_the_acceleration_factor(w):
    robot, g, prev, prev_vel = _braking_pedestrian()
    e1 = evaluate(robot, np.zeros(2), g, prev, prev_vel, ped_discs(1), SPEC, sef="sef1")
    e2 = evaluate(robot, np.zeros(2), g, prev, prev_vel, ped_discs(1), SPEC, sef="sef2", accel_weight=w)
    np.testing.assert_allclose(e2.social_term, e1.social_term * (1.0 + w * 2.5))
    # SEF1 ignores the weight
    e1w = evaluate(robot, np.zeros(2), g, prev, prev_vel, ped_discs(1), SPEC, sef="sef1", accel_weight=w)
    np.testing.assert_array_equal(e1w.social_term, e1.social_term)


def _rewards(**cfg):
    a, b = _pair(dict(k=40, **cfg), crowd(RECT), RECT)
    for _ in range(6):
        assert a.iterate() == b.iterate()
    ta, tb = a._run.tree, b._run.tree
    np.testing.assert_allclose(ta.reward[:ta.size], tb.reward[:tb.size], rtol=0, atol=1e-9)
    return ta.reward[:ta.size].copy()


def test_weight_changes_the_tree_and_zero_is_sef1_in_both_engines():
    w1, w4 = _rewards(sef="sef2"), _rewards(sef="sef2", sef2_accel_weight=4.0)
    n = min(len(w1), len(w4))
    assert not np.allclose(w1[:n], w4[:n])  # the weight reaches the scores
    np.testing.assert_array_equal(_rewards(sef="sef2", sef2_accel_weight=0.0), _rewards(sef="sef1"))
    np.testing.assert_array_equal(_rewards(sef="sef2", sef2_accel_weight=1.0), w1)  # the default is the paper's


@pytest.mark.parametrize("w", [-0.1, 1000.5])
def test_weight_out_of_range_is_one_line(w):
    with pytest.raises(ValueError, match=r"sef2_accel_weight must be in \[0, 1000\]"):
        SearchConfig(iterations=1, sef="sef2", sef2_accel_weight=w)
    with pytest.raises(PlannerError) as exc:
        make_planner("mcts-cv", iterations=1, sef2_accel_weight=w)
    assert "\n" not in str(exc.value) and "sef2_accel_weight" in str(exc.value)


def test_planner_option_reaches_the_sef2_planner_config():
    assert make_planner("mcts-cv", iterations=1, sef2_accel_weight=3.0).config.sef2_accel_weight == 3.0
    assert make_planner("mcts-cv", iterations=1).config.sef2_accel_weight == 1.0
