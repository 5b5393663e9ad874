"""The compiled social force step against the numpy reference, step by step on hard scenes."""

import numpy as np
import pytest

from planner.road.drivable import DrivableMap, Lane
from sumo_crowd.crowd import ConstantVelocity, CrowdState, Scene, SocialForce, SocialForceParams
from sumo_crowd.crowd.base import nearest_neighbours

DT = 0.1
CORRIDOR = DrivableMap.from_shapes([Lane(np.array([[-10.0, 0.0], [10.0, 0.0]]), 4.0, directed=False)],
                                   resolution=0.1)


def _crowd(rng, n):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pos = np.c_[3.0 * np.cos(a), 1.6 * np.sin(a)] + rng.normal(0, 0.05, (n, 2))
    vel = rng.normal(0, 0.8, (n, 2))
    vel[0] = 0.0  # heading falls back to the goal direction
    goal = -pos + rng.normal(0, 0.3, (n, 2))
    goal[1] = pos[1] + 0.2  # within the arrival distance
    return pos, vel, goal, rng.uniform(0.8, 2.0, n)


def _compare(make, walkable, per_ped_vehicles, steps=25, seed=0):
    """Run the numpy model; at every step also step the compiled one from the same state and compare."""
    rng = np.random.default_rng(seed)
    n = 24
    pos, vel, goal, v0 = _crowd(rng, n)
    car = np.array([[-6.0, 0.3, 0.1, 3.0, 4.5, 1.8], [4.0, -1.0, np.pi, 1.0, 2.0, 1.2]])
    moved = reverted = 0
    for s in range(steps):
        nb = nearest_neighbours(pos, vel, 8)
        if per_ped_vehicles:  # replay layout: each pedestrian its own rows, some invalid, neighbours replayed
            veh = np.broadcast_to(car, (n,) + car.shape).copy()
            valid = rng.random((n, 2)) < 0.8
            scene = Scene(nb[0], nb[1], nb[2], veh, valid, None, walkable)
        else:
            scene = Scene(nb[0], nb[1], nb[2], car[None].copy(), np.ones((1, 2), bool), nb[3], walkable)
        state = CrowdState(pos, vel, goal, v0)
        ref_pos, ref_vel = make(False).step(state, scene, DT)
        got_pos, got_vel = make(True).step(state, scene, DT)
        np.testing.assert_allclose(got_pos, ref_pos, rtol=0, atol=1e-9)
        np.testing.assert_allclose(got_vel, ref_vel, rtol=0, atol=1e-8)
        moved += int((np.linalg.norm(ref_pos - pos, axis=1) > 1e-3).sum())
        reverted += int((ref_pos == pos).all(axis=1).sum())
        pos, vel = ref_pos, ref_vel
        car[:, 0] += DT * car[:, 3] * np.cos(car[:, 2])
        car[:, 1] += DT * car[:, 3] * np.sin(car[:, 2])
    assert moved > steps * n // 2  # the scene was not frozen
    return reverted


@pytest.mark.parametrize("walkable", [None, CORRIDOR], ids=["open", "corridor"])
@pytest.mark.parametrize("per_ped", [False, True], ids=["shared-vehicles", "replay-vehicles"])
def test_compiled_step_matches_numpy(walkable, per_ped):
    strong = SocialForceParams(tau=0.3, ped_strength=8.0, ped_range=0.3, veh_strength=20.0, veh_lateral=2.0,
                               veh_yield=0.5, veh_v50=0.8,
                               veh_behind=0.3, veh_rest=0.2, ttc_strength=4.0, ttc_horizon=0.8)
    reverted = _compare(lambda c: SocialForce(strong, compiled=c), walkable, per_ped)
    assert reverted >= 0
    _compare(lambda c: SocialForce(strong, vehicles=False, compiled=c), walkable, per_ped, steps=10)


def test_compiled_limits_match_numpy_with_pushes_and_reverts():
    # weak forces: people walk into each other and the walls, so the limits (push, slide, revert) work
    weak = SocialForceParams(tau=0.2, ped_strength=0.01, veh_strength=0.01, wall_strength=0.01)
    reverted = _compare(lambda c: SocialForce(weak, compiled=c), CORRIDOR, False, steps=30, seed=3)
    assert reverted > 0  # some steps were undone: the revert path was compared too
    _compare(lambda c: ConstantVelocity(compiled=c), CORRIDOR, False, steps=15, seed=4)


def test_compiled_neighbours_and_line_checks_match_numpy():
    from sumo_crowd.worlds.sumo.pedestrians import neighbours
    from sumo_crowd.worlds.sumo.walk_kernels import line_clear

    rng = np.random.default_rng(5)
    pos, vel = rng.uniform(-12, 12, (40, 2)), rng.normal(0, 1, (40, 2))
    ref, got = nearest_neighbours(pos, vel, 8), neighbours(pos, vel, 8)
    assert not got[2].all() and got[2].any()  # some beyond the 10 m radius
    for i in range(len(pos)):
        assert set(ref[3][i][ref[2][i]]) == set(got[3][i][got[2][i]])
        np.testing.assert_array_equal(got[0][i][got[2][i]], pos[got[3][i][got[2][i]]])
    start, end = rng.uniform(-10, 10, (50, 2)), rng.uniform(-10, 10, (50, 2))
    line = start[:, None] + np.linspace(0, 1, 12)[None, :, None] * (end - start)[:, None]
    want = (CORRIDOR.clearance_at(line) >= 0.2).all(axis=1)
    got = [line_clear(*a, *b, 12, 0.2, *CORRIDOR.raster()) for a, b in zip(start.tolist(), end.tolist())]
    np.testing.assert_array_equal(got, want)
    assert want.any() and not want.all()
