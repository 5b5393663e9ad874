"""Who moved into whom: nearest points, the closing-speed split, disc robots."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from planner.tracks import TRACK_COLUMNS
from planner.types import PEDESTRIAN, VEHICLE, RobotSpec
from sumo_crowd.episode.contact import (
    collision_fields,
    encounter,
    nearest_points,
    robot_clearances,
    robot_dims,
    robot_shape_of,
    unit_towards_agent,
)
from sumo_crowd.episode.collisions import clearances


def test_nearest_points_rectangle_robot():
    # robot 2 x 1.2 at the origin facing +x; pedestrian ahead-left of its front-left corner
    p_r, p_a = nearest_points([0, 0, 0], "rect", 2.0, 1.2, PEDESTRIAN, [2.0, 1.6], 0.0, [0.6, 0.6])
    np.testing.assert_allclose(p_r, [1.0, 0.6])
    d = np.array([1.0, 1.0]) / np.sqrt(2)
    np.testing.assert_allclose(p_a, np.array([2.0, 1.6]) - 0.3 * d)
    # a car alongside, parallel: the line between them is the robot's left normal
    u = unit_towards_agent([0, 0, 0], "rect", 2.0, 1.2, VEHICLE, [0.5, 3.0], 0.0, [4.0, 1.8])
    np.testing.assert_allclose(u, [0.0, 1.0], atol=1e-9)
    # rotated robot (heading 90 deg): its "front" now points +y
    p_r, _ = nearest_points([0, 0, np.pi / 2], "rect", 2.0, 1.2, PEDESTRIAN, [0.0, 3.0], 0.0, [0.6, 0.6])
    np.testing.assert_allclose(p_r, [0.0, 1.0], atol=1e-9)


def test_disc_robot_clearance_and_direction():
    disc = RobotSpec.disc(0.3, v_max=1.0, dt=0.25)
    assert robot_shape_of(disc) == "disc" and robot_dims(disc) == (0.6, 0.6)
    assert robot_shape_of(RobotSpec()) == "rect"
    assert robot_shape_of(object()) == "rect"
    c = robot_clearances(np.array([0, 0, 1.0, 0]), "disc", 0.6, 0.6, np.array([PEDESTRIAN, VEHICLE]),
                         np.array([[1.0, 0.0], [0.0, 3.0]]), np.array([0.0, 0.0]), np.array([[0.6, 0.6], [4.0, 1.8]]))
    np.testing.assert_allclose(c, [1.0 - 0.3 - 0.3, 3.0 - 0.9 - 0.3])
    rect = robot_clearances(np.array([0, 0, 0, 0]), "rect", 2.0, 1.2, np.array([PEDESTRIAN]), np.array([[3.0, 0.0]]),
                            np.zeros(1), np.array([[0.6, 0.6]]))
    assert rect[0] == pytest.approx(clearances(np.zeros(4), 2.0, 1.2, np.array([PEDESTRIAN]), np.array([[3.0, 0.0]]),
                                               np.zeros(1), np.array([[0.6, 0.6]]))[0])
    u = unit_towards_agent([0, 0, 0], "disc", 0.6, 0.6, PEDESTRIAN, [3.0, 4.0], 0.0, [0.6, 0.6])
    np.testing.assert_allclose(u, [0.6, 0.8])


def _tracks(robot_xy, robot_v, agent_xy, agent_v, kind="pedestrian", dt=0.2):
    rows = []
    for k in range(2):
        t = k * dt
        rx, ry = np.asarray(robot_xy) + np.asarray(robot_v) * t
        ax, ay = np.asarray(agent_xy) + np.asarray(agent_v) * t
        rows.append(("e", k, t, "robot", "robot", rx, ry, *robot_v, 0.0, 2.0, 1.2))
        size = (4.0, 1.8) if kind == "vehicle" else (0.6, 0.6)
        rows.append(("e", k, t, "x1", kind, ax, ay, *agent_v, 0.0, *size))
    return pd.DataFrame(rows, columns=list(TRACK_COLUMNS))


def test_closing_speed_split_head_on_and_from_the_side():
    # head-on: robot 1 m/s east, pedestrian 0.5 m/s west, straight ahead
    e = encounter(_tracks([0, 0], [1.0, 0.0], [2.0, 0.0], [-0.5, 0.0]), "x1", 1)
    assert e["robot_part"] == pytest.approx(1.0) and e["agent_part"] == pytest.approx(0.5)
    assert e["closing"] == pytest.approx(1.5) and e["before_step"] == 0 and e["kind"] == "pedestrian"
    # pedestrian crossing from the robot's left at 1.3 m/s while the robot drives along: the line
    # between them is the robot's left normal, so the robot's own part is ~0
    e = encounter(_tracks([0, 0], [1.0, 0.0], [0.0, 1.2], [0.0, -1.3]), "x1", 1)
    assert e["robot_part"] == pytest.approx(0.0, abs=1e-9) and e["agent_part"] == pytest.approx(1.3)
    assert e["robot_speed"] == pytest.approx(1.0) and e["agent_speed"] == pytest.approx(1.3)
    # the robot backs away: negative part
    e = encounter(_tracks([0, 0], [-0.4, 0.0], [2.0, 0.0], [0.0, 0.0]), "x1", 1)
    assert e["robot_part"] == pytest.approx(-0.4)


def test_a_robot_turning_on_the_spot_sweeps_its_corner_into_the_agent():
    # robot 2 x 1.2 at the origin, speed 0, turning +0.35 rad in one 0.2 s step; a pedestrian standing
    # 0.1 m beside the front half of its left side: the front swings into it
    t = _tracks([0, 0], [0.0, 0.0], [0.9, 1.05], [0.0, 0.0])
    t.loc[(t.agent_id == "robot") & (t.step == 1), "heading"] = 0.35
    e = encounter(t, "x1", 1)
    assert e["robot_speed"] == pytest.approx(0.0)  # the centre did not move
    ped = (np.array([PEDESTRIAN]), np.array([[0.9, 1.05]]), np.zeros(1), np.array([[0.6, 0.6]]))
    before = robot_clearances(np.array([0, 0, 0.0, 0]), "rect", 2.0, 1.2, *ped)[0]
    after = robot_clearances(np.array([0, 0, 0.35, 0]), "rect", 2.0, 1.2, *ped)[0]
    assert after < 0 < before  # the turn alone made the contact
    assert e["robot_part"] == pytest.approx((before - after) / 0.2) and e["robot_part"] > 0.2  # robot at fault
    assert e["agent_part"] == pytest.approx(0.0)
    # the side, not only a corner: a pedestrian beside the rear half; turning left swings the rear into it
    t = _tracks([0, 0], [0.0, 0.0], [-0.6, -1.0], [0.0, 0.0])
    t.loc[(t.agent_id == "robot") & (t.step == 1), "heading"] = 0.35
    assert encounter(t, "x1", 1)["robot_part"] > 0.2
    # turning the other way swings it away; a disc robot's turn moves nothing
    t.loc[(t.agent_id == "robot") & (t.step == 1), "heading"] = -0.35
    assert encounter(t, "x1", 1)["robot_part"] < 0
    assert encounter(t, "x1", 1, shape="disc")["robot_part"] == pytest.approx(0.0)


def test_collision_fields_pick_the_touching_agent():
    t = _tracks([0, 0], [1.0, 0.0], [1.1, 0.0], [0.0, 0.0], kind="vehicle")  # bumper to bumper at step 1
    f = collision_fields(t, "collision")
    assert f["collision_kind"] == "vehicle" and f["collision_approach_mps"] == pytest.approx(1.0)
    assert collision_fields(t, "success")["collision_kind"] == ""
