import numpy as np

from planner.kinematics import unicycle_step
from planner.types import ActionSet, Observation, PlannerContext, RobotSpec
from planner.baselines.straight import StraightPlanner


def obs_at(state, goal):
    h = np.full((20, 2), np.nan)
    h[-1] = state[:2]
    return Observation(0.0, np.asarray(state, float), np.asarray(goal, float), h, (), np.zeros(0, np.int8),
                       np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2)), np.zeros((0, 20, 2)))


def drive(start, goal, steps=400):
    p = StraightPlanner()
    spec, actions = RobotSpec(), ActionSet()
    p.reset(PlannerContext(goal=np.asarray(goal, float), robot_spec=spec, action_set=actions), seed=0)
    s = np.asarray(start, float)
    for k in range(steps):
        if np.hypot(*(s[:2] - goal)) <= 0.5:
            return k, s
        a = p.plan(obs_at(s, goal))
        assert a.index is not None and 0 <= a.index < len(actions)
        s = unicycle_step(s, a.accel, a.yaw, spec.dt, spec.v_max)
    return None, s


def test_turns_toward_goal_and_speeds_up():
    p = StraightPlanner()
    p.reset(PlannerContext(goal=np.array([0.0, 10.0])), seed=0)
    a = p.plan(obs_at([0, 0, 0, 0], [0, 10]))
    assert a.yaw == np.deg2rad(20.0)  # goal 90 degrees to the left: the sharpest left turn
    a = p.plan(obs_at([0, 0, np.pi / 2, 1.0], [0, 10]))
    assert a.yaw == 0.0 and a.accel == 0.05  # facing the goal: full speed-up


def test_reaches_goals_in_every_direction_without_orbiting():
    for ang in np.linspace(-np.pi, np.pi, 9)[:-1]:
        goal = 12.0 * np.array([np.cos(ang), np.sin(ang)])
        k, s = drive([0.0, 0.0, 0.3, 0.0], goal)
        assert k is not None, (ang, s)
    k, s = drive([0.0, 0.0, 0.0, 2.0], np.array([0.0, 1.5]))  # close goal at full speed, 90 deg off
    assert k is not None


def test_slows_down_near_goal():
    p = StraightPlanner()
    p.reset(PlannerContext(goal=np.array([1.0, 0.0])), seed=0)
    a = p.plan(obs_at([0, 0, 0, 2.0], [1.0, 0.0]))
    assert a.accel < 0


def test_holonomic_straight_drives_at_full_speed_and_stops_at_the_goal():
    from planner.baselines.straight import HolonomicStraightPlanner
    from planner.types import RobotSpec

    p = HolonomicStraightPlanner()
    p.reset(PlannerContext(goal=np.array([3.0, 4.0]), robot_spec=RobotSpec.disc(0.3, 1.0, 0.25)), seed=0)
    a = p.plan(obs_at([0, 0, 0, 0], [3.0, 4.0]))
    assert a.kind == "holonomic" and np.allclose(a.velocity, [0.6, 0.8])
    a = p.plan(obs_at([2.94, 3.92, 0, 1.0], [3.0, 4.0]))  # 0.1 m short: one step lands on the goal
    assert np.allclose(np.multiply(a.velocity, 0.25), [0.06, 0.08])
