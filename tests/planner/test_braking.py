import numpy as np
import pytest

from planner.safety.braking import BrakingCheck, strongest_decel
from planner.cost import AgentDiscs
from planner.types import PEDESTRIAN, VEHICLE, ActionSet, RobotSpec

SPEC = RobotSpec()  # 2.0 x 1.2 m, v_max 2, dt 0.2
CHECK = BrakingCheck(decel=0.4)  # 2 m/s^2


def peds(n):
    return AgentDiscs.from_agents(np.full(n, PEDESTRIAN), np.full((n, 2), 0.6), np.zeros(n))


def fault(robot, pos, vel, kind=(PEDESTRIAN,), size=((0.6, 0.6),), heading=(0.0,), check=CHECK):
    kind = np.asarray(kind)
    discs = AgentDiscs.from_agents(kind, np.asarray(size, float), np.asarray(heading, float))
    return check.fault_gap(np.asarray([robot], float), np.asarray([pos], float), np.asarray([vel], float), discs,
                           SPEC, kind)[0]


def test_braking_distance_decides_safety_for_a_standing_pedestrian():
    # 2 m/s, braking 0.4 m/s per 0.2 s step: 0.32 + 0.24 + 0.16 + 0.08 = 0.8 m to a standstill
    front = 1.0 + 0.3  # half the robot's length + the pedestrian's radius
    assert fault([0, 0, 0, 2.0], [[front + 0.8 + 0.35, 0.0]], [[0, 0]]) > 0  # stops short, margin kept
    assert fault([0, 0, 0, 2.0], [[front + 0.6, 0.0]], [[0, 0]]) < 0  # cannot stop in time
    assert fault([0, 0, 0, 0.0], [[front + 0.05, 0.0]], [[0, 0]]) == np.inf  # standing robot: never at fault


def test_a_pedestrian_walking_into_a_standing_robot_is_not_its_fault_but_a_car_is_not_to_be_waited_for():
    assert fault([0, 0, 0, 0.0], [[3.0, 0.0]], [[-1.5, 0.0]]) == np.inf
    car = dict(kind=(VEHICLE,), size=((4.3, 1.8),), heading=(-np.pi / 2,))
    assert fault([0, 0, 0, 0.0], [[0.0, 4.0]], [[0.0, -5.0]], **car) < 0  # the robot stands in its path
    assert fault([0, 0, 0, 0.0], [[0.0, 30.0]], [[0.0, -5.0]], **car) > 0  # far away: it stands clear
    behind = dict(kind=(VEHICLE,), size=((4.3, 1.8),), heading=(0.0,))
    assert fault([0, 0, 0, 0.0], [[-4.0, 0.0]], [[5.0, 0.0]], **behind) == np.inf  # a follower brakes itself


def test_driving_away_from_an_agent_is_safe_and_the_strongest_deceleration_comes_from_the_action_set():
    assert fault([0, 0, 0, 2.0], [[-1.5, 0.0]], [[1.0, 0.0]]) == np.inf  # overtaken from behind
    assert strongest_decel(ActionSet.for_robot(1.0, 2.0, 0.2).accels) == pytest.approx(0.4)
    with pytest.raises(ValueError, match="cannot brake"):
        strongest_decel((0.0, 0.1))


def test_time_to_collision_driving_on():
    check = BrakingCheck(decel=0.4, margin0=0.0, margin_rate=0.0, ttc_horizon=3.0, ttc_samples=30)
    robot = np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, np.pi / 2, 1.0]])
    pos = np.array([[[4.3, 0.0]], [[4.3, 0.0]]])  # 3 m from the front bumper, straight ahead of the first
    ttc = check.time_to_collision(robot, pos, np.zeros_like(pos), peds(1), SPEC)
    assert ttc[0] == pytest.approx(2.9, abs=0.11) and ttc[1] == pytest.approx(3.0)


def test_turning_on_the_spot_into_someone_beside_the_robot_is_unsafe():
    # the robot (2.0 x 1.2 m) stands at the origin; a pedestrian 0.05 m beside the front half of its
    # left side. Turning left swings the front into it; standing, turning right or backing off do not
    robot = np.array([0.0, 0.0, 0.0, 0.0])
    ped = np.array([[0.6, 0.6 + 0.3 + 0.05]])
    nxt = np.array([[0.0, 0.0, 0.35, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, -0.35, 0.0]])
    gaps = CHECK.sweep_gap(robot, nxt, ped, peds(1), SPEC)
    assert gaps[0] < 0 and gaps[1] == np.inf and gaps[2] == np.inf
    # far from everyone a turn is safe; the braking test alone saw all three as safe (the robot stands)
    assert CHECK.sweep_gap(robot, nxt, ped + [0.0, 2.0], peds(1), SPEC).min() > 0
    assert (CHECK.fault_gap(nxt, np.broadcast_to(ped, (3, 1, 2)), np.zeros((3, 1, 2)), peds(1), SPEC) == np.inf).all()


def test_turning_into_someone_walking_up_to_the_robot_is_unsafe_though_it_clears_them_where_they_stand():
    # a pedestrian 0.5 m beside the front half of the left side, walking at 1.5 m/s towards it: held where
    # it is, the left turn leaves it more than the margin; walking on, the turn meets it. Standing still
    # and turning away stay safe (the robot's own motion does not shrink that gap)
    robot = np.array([0.0, 0.0, 0.0, 0.0])
    ped = np.array([[0.6, 0.6 + 0.3 + 0.5]])
    nxt = np.array([[0.0, 0.0, 0.35, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, -0.35, 0.0]])
    assert CHECK.sweep_gap(robot, nxt, ped, peds(1), SPEC).min() > 0
    gaps = CHECK.sweep_gap(robot, nxt, ped, peds(1), SPEC, np.array([[0.0, -1.5]]))
    assert gaps[0] < 0 and gaps[1] == np.inf and gaps[2] == np.inf
