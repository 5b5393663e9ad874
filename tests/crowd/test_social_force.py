import json

import numpy as np
import pytest

from planner.road.drivable import DrivableMap, Lane
from sumo_crowd.crowd import (MAX_OVERLAP, MAX_STEP_SPEED, ConstantVelocity, CrowdState, Scene, SocialForce,
                              SocialForceParams, load_params, make_model)
from sumo_crowd.crowd.base import BODY_RADIUS, nearest_neighbours
from sumo_crowd.crowd.forces import vehicle_distance

DT = 0.1


def run(model, pos, vel, goal, v0, vehicles=None, walkable=None, steps=60, k=8, veh_motion=None):
    """Simulate a small all-simulated crowd; -> list of positions per step (incl. the start)."""
    pos, vel = np.asarray(pos, float), np.asarray(vel, float)
    goal, v0 = np.asarray(goal, float), np.asarray(v0, float)
    veh = np.zeros((1, 0, 6)) if vehicles is None else np.asarray(vehicles, float).reshape(1, -1, 6).copy()
    out = [pos]
    for _ in range(steps):
        nb = nearest_neighbours(pos, vel, k)
        scene = Scene(nb[0], nb[1], nb[2], veh, np.ones(veh.shape[:2], bool), nb[3], walkable)
        pos, vel = model.step(CrowdState(pos, vel, goal, v0), scene, DT)
        out.append(pos)
        if veh.shape[1]:
            c, s = np.cos(veh[0, :, 2]), np.sin(veh[0, :, 2])
            veh[0, :, 0] += DT * veh[0, :, 3] * c
            veh[0, :, 1] += DT * veh[0, :, 3] * s
    return out, veh


def pair_gaps(pos):
    d = np.linalg.norm(pos[:, None] - pos[None], axis=2)
    np.fill_diagonal(d, np.inf)
    return d


def test_hard_limits_hold_in_a_squeezed_crowd():
    # 30 people walk at one point from a ring while a car drives through: strong forces everywhere
    rng = np.random.default_rng(1)
    a = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    pos = np.c_[6 * np.cos(a), 6 * np.sin(a)] + rng.normal(0, 0.05, (30, 2))
    params = SocialForceParams(ped_strength=20.0, veh_strength=30.0, tau=0.1)
    car = [[-8.0, 0.0, 0.0, 4.0, 4.5, 1.8]]
    traj, _ = run(SocialForce(params), pos, np.zeros((30, 2)), np.zeros((30, 2)), np.full(30, 1.8), car, steps=80)
    for before, after in zip(traj, traj[1:]):
        step_speed = np.linalg.norm(after - before, axis=1) / DT
        assert step_speed.max() <= MAX_STEP_SPEED + 1e-9
        overlap = 2 * BODY_RADIUS - pair_gaps(after)
        assert overlap.max() <= MAX_OVERLAP + 1e-9
    # they did get close: the limits were doing work, not idle
    assert (2 * BODY_RADIUS - pair_gaps(traj[-1])).max() > 0.0


def test_pedestrians_stay_in_the_walkable_area():
    corridor = DrivableMap.from_shapes([Lane(np.array([[-10.0, 0.0], [10.0, 0.0]]), 3.0, directed=False)],
                                       resolution=0.1)
    pos = np.array([[-5.0, 1.2], [-5.0, -1.2], [0.0, 0.5]])
    goal = np.array([[5.0, 8.0], [5.0, -8.0], [0.0, 20.0]])  # goals beyond the walls
    car = [[-12.0, 0.0, 0.0, 3.0, 4.0, 1.8]]
    traj, _ = run(SocialForce(SocialForceParams(veh_strength=30.0)), pos, np.zeros((3, 2)), goal, np.full(3, 2.0),
                  car, walkable=corridor, steps=80)
    for p in traj:
        assert (corridor.clearance_at(p) >= 0.0).all()
    assert np.linalg.norm(traj[-1] - pos, axis=1).max() > 1.0  # they moved (along the corridor)


def test_reactive_pedestrian_avoids_an_oncoming_car_the_blind_one_does_not():
    # a pedestrian walks east along y=0.3; a car comes west at 3 m/s on the same line
    pos, vel, goal = np.array([[0.0, 0.3]]), np.array([[1.2, 0.0]]), np.array([[30.0, 0.3]])
    car = [[14.0, 0.0, np.pi, 3.0, 4.5, 1.8]]
    closest = {}
    for name in ("reactive", "reactive-blind"):
        params = SocialForceParams(veh_strength=8.0, veh_range=1.0, veh_ahead=0.5, veh_lateral=1.0)
        traj, _ = run(make_model(name, params), pos, vel, goal, [1.2], car, steps=40)
        veh_track = np.array([[14.0 - 3.0 * DT * s, 0.0, np.pi, 3.0, 4.5, 1.8] for s in range(41)])
        closest[name] = min(vehicle_distance(p, veh_track[s][None, None])[0, 0] for s, p in enumerate(traj))
    assert closest["reactive-blind"] == 0.0  # walks into the car
    assert closest["reactive"] > 0.3


def test_constant_velocity_keeps_its_velocity():
    traj, _ = run(ConstantVelocity(), [[0.0, 0.0], [5.0, 5.0]], [[1.0, 0.5], [-0.5, 0.0]], [[9, 9], [9, 9]],
                  [1.0, 1.0], steps=10)
    np.testing.assert_allclose(traj[-1], [[1.0, 0.5], [4.5, 5.0]], atol=1e-9)


def test_params_round_trip_and_bad_files(tmp_path):
    p = SocialForceParams(tau=0.7, veh_strength=4.0)
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"params": p.to_dict()}))
    assert load_params(f) == p
    f.write_text(json.dumps({"params": {"tau": 1.0, "bogus": 2}}))
    with pytest.raises(ValueError, match="bogus"):
        load_params(f)
    with pytest.raises(ValueError, match="does not exist"):
        load_params(tmp_path / "missing.json")
    assert isinstance(load_params(), SocialForceParams)  # the shipped file (or defaults)
    with pytest.raises(ValueError, match="unknown crowd model"):
        make_model("striping")


def test_no_step_ends_inside_a_vehicle_body_and_yield_slows_down():
    # a pedestrian walks straight at a parked car's side; its goal lies beyond the car
    pos, vel, goal = np.array([[0.0, -3.0]]), np.array([[0.0, 1.3]]), np.array([[0.0, 6.0]])
    car = [[0.0, 0.0, 0.0, 0.0, 4.5, 1.8]]
    body = np.array([car])
    traj, _ = run(SocialForce(SocialForceParams(veh_strength=0.01)), pos, vel, goal, [1.3], car, steps=40)
    gaps = [vehicle_distance(p, body)[0, 0] for p in traj]
    assert min(gaps) >= BODY_RADIUS - 1e-6  # held outside the body although its force is almost nil
    blind, _ = run(make_model("reactive-blind", SocialForceParams()), pos, vel, goal, [1.3], car, steps=40)
    assert min(vehicle_distance(p, body)[0, 0] for p in blind) == 0.0
    # veh_yield: the same walker near a moving car holds back more
    moving = [[-6.0, -1.5, 0.0, 2.0, 4.5, 1.8]]
    fast, _ = run(SocialForce(SocialForceParams()), pos, vel, goal, [1.3], moving, steps=10)
    slow, _ = run(SocialForce(SocialForceParams(veh_yield=0.9)), pos, vel, goal, [1.3], moving, steps=10)
    assert np.linalg.norm(slow[-1] - pos) < np.linalg.norm(fast[-1] - pos) - 0.05


def test_speed_gate_and_behind_weight_of_the_vehicle_force():
    from sumo_crowd.crowd.forces import vehicles_term

    pos = np.array([[4.0, 0.5], [-4.0, 0.5]])  # ahead of and behind a car at the origin heading +x
    valid = np.ones((1, 1), bool)
    parked, moving = np.array([[[0.0, 0.0, 0.0, 0.0, 4.5, 1.8]]]), np.array([[[0.0, 0.0, 0.0, 2.0, 4.5, 1.8]]])
    base = vehicles_term(pos, moving, valid, 3.0, 1.0, 0.3, 0.5)
    assert (np.linalg.norm(base, axis=1) > 0.1).all()
    # gate: nothing from a parked car, half (v50 = v) from the moving one; behind: that side's share only
    assert np.abs(vehicles_term(pos, parked, valid, 3.0, 1.0, 0.3, 0.5, v50=1.0)).max() == 0.0
    np.testing.assert_allclose(vehicles_term(pos, moving, valid, 3.0, 1.0, 0.3, 0.5, v50=2.0), 0.5 * base)
    got = vehicles_term(pos, moving, valid, 3.0, 1.0, 0.3, 0.5, behind=0.25)
    np.testing.assert_allclose(got, [base[0], 0.25 * base[1]])
    # rest: a stopped car keeps that share of the full force (its body is an obstacle), a moving one more
    full_parked = vehicles_term(pos, parked, valid, 3.0, 1.0, 0.3, 0.5)
    np.testing.assert_allclose(vehicles_term(pos, parked, valid, 3.0, 1.0, 0.3, 0.5, v50=1.0, rest=0.4),
                               0.4 * full_parked)
    np.testing.assert_allclose(vehicles_term(pos, moving, valid, 3.0, 1.0, 0.3, 0.5, v50=2.0, rest=0.4),
                               (0.4 + 0.6 * 0.5) * base)


def test_ttc_term_pushes_out_of_a_coming_conflict_only():
    from sumo_crowd.crowd.forces import ttc_term

    valid = np.ones((1, 1), bool)
    car = np.array([[[-10.0, 0.0, 0.0, 3.0, 4.5, 1.8]]])  # heading +x at 3 m/s
    # one pedestrian will cross the car's path just left of it, one walks away from a car behind it
    pos = np.array([[2.0, 1.5], [-20.0, 0.0]])
    vel = np.array([[0.0, -0.3], [-3.5, 0.0]])
    f = ttc_term(pos, vel, car, valid, 5.0, 1.0, 2.0)
    assert f[0, 1] > 0.05  # pushed to the left (+y), out of the predicted closest approach
    assert np.abs(f[1]).max() == 0.0  # closest approach lies in the past: no force
    assert np.abs(ttc_term(pos, vel, car, valid, 0.0, 1.0, 2.0)).max() == 0.0  # off


@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "compiled"])
def test_no_step_into_where_a_vehicle_is_now_nor_where_it_will_be(compiled):
    # a car at the origin heading +x at 2 m/s (0.4 m on in a 0.2 s step); a walker 0.35 m behind its
    # rear bumper walking after it at 1.3 m/s: where the car will be, the step is clear; where it is now
    # (it may brake), it would end 0.09 m from the body: held at least a body radius off both
    car = np.array([[[0.0, 0.0, 0.0, 2.0, 4.5, 1.8]]])
    pos = np.array([[-2.25 - 0.35, 0.0]])
    state = CrowdState(pos, np.array([[1.3, 0.0]]), np.array([[20.0, 0.0]]), np.array([1.3]))
    scene = Scene(np.zeros((1, 0, 2)), np.zeros((1, 0, 2)), np.zeros((1, 0), bool), car, np.ones((1, 1), bool))
    params = SocialForceParams(tau=0.05, veh_strength=0.01, veh_lateral=0.0, speed_ratio=1.5)
    new, _ = SocialForce(params, compiled=compiled).step(state, scene, 0.2)
    assert new[0, 0] > pos[0, 0]  # it did walk on
    assert vehicle_distance(new, car)[0, 0] >= BODY_RADIUS - 1e-9
