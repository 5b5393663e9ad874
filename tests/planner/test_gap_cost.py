"""Gap acceptance (planner/gap_cost.py): being where a crossing car will be within the gap time costs."""

import numpy as np
import pytest

from planner.gap_cost import GapCost
from planner.mcts.search import SearchConfig
from planner.types import PEDESTRIAN, VEHICLE

DT = 0.2


def crossing_car(t_at_origin_s=2.0, speed=8.0, steps=40):
    """A car driving north along x = 0, at the origin at ``t_at_origin_s``."""
    t = np.arange(steps + 1) * DT
    return np.stack([np.zeros_like(t), (t - t_at_origin_s) * speed], axis=1)[:, None, :]


def test_costs_the_robot_on_the_crossing_car_s_path_within_the_gap_only():
    gap = GapCost.from_paths(crossing_car(), np.array([VEHICLE]), DT, weight=10.0, gap_s=1.0)
    robot = np.array([[0.0, 0.0, 0.0, 5.0]] * 4)  # heading east, across the car's path
    cost = gap.terms(robot, np.array([10, 7, 2, 18]))  # the car is there at step 10
    assert cost[0] == pytest.approx(10.0)
    assert 0.0 < cost[1] < cost[0]  # 0.6 s before the car: still inside the 1 s gap, less
    assert cost[2] == 0.0 and cost[3] == 0.0  # the car 1.6 s (5 m) away at either end of the window
    beside = gap.terms(np.array([[4.0, 0.0, 0.0, 5.0]]), np.array([10]))
    assert beside[0] == 0.0  # 4 m beside the car's path: beyond the reach


def test_followers_in_the_robot_s_lane_and_pedestrians_do_not_count():
    gap = GapCost.from_paths(crossing_car(), np.array([VEHICLE]), DT, weight=10.0, gap_s=1.0)
    ahead = gap.terms(np.array([[0.0, 0.0, np.pi / 2, 5.0]]), np.array([10]))  # robot heading north too
    assert ahead[0] == 0.0
    ped = GapCost.from_paths(crossing_car(), np.array([PEDESTRIAN]), DT, weight=10.0, gap_s=1.0)
    assert ped.terms(np.array([[0.0, 0.0, 0.0, 5.0]]), np.array([10]))[0] == 0.0


def test_config_checks():
    with pytest.raises(ValueError):
        SearchConfig(iterations=1, gap_weight=-1.0)
    with pytest.raises(ValueError):
        SearchConfig(iterations=1, gap_reach=0.0)
