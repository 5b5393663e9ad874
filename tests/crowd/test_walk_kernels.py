"""The reactive walkers' compiled bookkeeping: waypoint progress, local goals, sub-step positions, Frame rows."""

import math

import numpy as np

from planner.road.drivable import DrivableMap, Lane
from sumo_crowd.worlds.sumo.pedestrians import LINE_CLEARANCE_M, LINE_POINTS, RELEASE_M, REACH_M
from sumo_crowd.worlds.sumo.walk_kernels import local_goals, patch_rows, substeps

# an L-shaped walkway: along y = 0 from x = 0 to 10, then up x = 10 to y = 10 (2 m wide)
L_WALK = DrivableMap.from_shapes([Lane(np.array([[-1.0, 0.0], [10.0, 0.0]]), 2.0, directed=False),
                                  Lane(np.array([[10.0, -1.0], [10.0, 10.0]]), 2.0, directed=False)], [],
                                 resolution=0.1)
WP = np.array([[5.0, 0.0], [10.0, 0.0], [10.0, 5.0], [10.0, 10.0],   # walk 0
               [3.0, 0.0], [4.0, 0.0]])                               # walk 1
WALKS = np.array([[0, 4, 0], [4, 2, 0]], np.int64)


def _goals(pos, rows, walks, grid=True):
    g = (*L_WALK.raster(), True) if grid else (np.zeros(4), 2, 2, 0.0, 0.0, 1.0, False)
    return local_goals(np.asarray(pos, float), WP, walks, np.asarray(rows, np.int64), REACH_M, RELEASE_M,
                       LINE_POINTS, LINE_CLEARANCE_M, *g)


def test_the_goal_is_the_waypoint_after_next_only_where_the_straight_line_there_is_walkable():
    walks = WALKS.copy()
    # at the start of walk 0: (10, 0) is in plain sight along the walkway
    goal, done, n = _goals([[0.0, 0.0]], [0], walks)
    assert goal.tolist() == [[10.0, 0.0]] and n == 0 and not done.any() and walks[0, 2] == 0
    # past the first waypoint (within REACH_M of it): the next is (10, 0), and the corner hides (10, 5)
    goal, _, _ = _goals([[4.5, 0.0]], [0], walks)
    assert walks[0, 2] == 1 and goal.tolist() == [[10.0, 0.0]]
    # in open space the goal is always the next waypoint
    goal, _, _ = _goals([[4.5, 0.0]], [0], walks, grid=False)
    assert goal.tolist() == [[10.0, 0.0]]
    # round the corner: (10, 10) is in sight up the second leg
    goal, _, _ = _goals([[9.6, 0.3]], [0], walks)
    assert walks[0, 2] == 2 and goal.tolist() == [[10.0, 10.0]]


def test_a_walker_within_release_of_its_last_waypoint_is_done_and_only_that_walker():
    walks = WALKS.copy()
    goal, done, n = _goals([[0.0, 0.0], [3.9, 0.0], [2.0, 0.0]], [0, 1, 1], walks)
    assert done.tolist() == [False, True, False] and n == 1
    assert walks[1, 2] == 1  # the shared walk row moved on by the walker that reached (3, 0)
    np.testing.assert_array_equal(goal[1], [4.0, 0.0])


def test_sub_steps_are_numpys_linear_interpolation_bit_for_bit():
    rng = np.random.default_rng(3)
    old, new = rng.normal(0, 50, (9, 2)), rng.normal(0, 50, (9, 2))
    for n in (1, 2, 5):
        want = np.stack([old + (new - old) * (k / n) for k in range(1, n + 1)])
        np.testing.assert_array_equal(substeps(old, new, n), want)


def test_patched_rows_take_the_models_state_and_a_still_walker_keeps_its_heading():
    pos, vel, heading = np.zeros((4, 2)), np.zeros((4, 2)), np.full(4, 0.5)
    new_pos = np.array([[1.0, 2.0], [3.0, 4.0]])
    new_vel = np.array([[0.0, 0.0], [-1.0, 1.0]])
    patch_rows(pos, vel, heading, np.array([3, 1], np.int64), np.array([0, 1], np.int64), new_pos, new_vel)
    assert pos.tolist() == [[0, 0], [3, 4], [0, 0], [1, 2]] and vel.tolist() == [[0, 0], [-1, 1], [0, 0], [0, 0]]
    assert heading.tolist() == [0.5, math.atan2(1.0, -1.0), 0.5, 0.5]
