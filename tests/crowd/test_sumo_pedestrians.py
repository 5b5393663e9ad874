"""The reactive SUMO world: the crowd model drives SUMO's walkers within the hard limits, and they react
to the robot."""

import numpy as np
import pytest

from planner.types import PEDESTRIAN, Action
from sumo_crowd.crowd import MAX_OVERLAP, MAX_STEP_SPEED, make_model
from sumo_crowd.crowd.base import BODY_RADIUS
from sumo_crowd.crowd.forces import vehicle_distance
from sumo_crowd.errors import UserError
from sumo_crowd.worlds.sumo.scenarios import get_scenario, with_pedestrians
from sumo_crowd.worlds.sumo.simulator import SumoSimulator


def episode(scenario, seed, steps, model=None, pedestrians="reactive", accel=0.2):
    """Frames of a run with the robot driving straight ahead (speeding up by ``accel`` per step)."""
    spec = get_scenario(scenario)
    sim = SumoSimulator(pedestrians=pedestrians, crowd_model=model)
    frames = [sim.start(spec, seed)]
    walkable = sim.crowd.walkable if sim.crowd is not None else None
    try:
        for _ in range(steps):
            sim.apply(Action(accel, 0.0))
            frames.append(sim.advance())
    finally:
        sim.close()
    return spec, frames, walkable


def pedestrians(frame):
    ped = frame.kind == PEDESTRIAN
    return dict(zip([i for i, k in zip(frame.ids, frame.kind) if k == PEDESTRIAN], frame.pos[ped]))


@pytest.mark.parametrize("scenario,seed", [("shared_space", 2), ("crosswalk", 4), ("mixed_traffic", 0)])
def test_reactive_walkers_obey_the_hard_limits(scenario, seed):
    spec, frames, walkable = episode(scenario, seed, 80)
    assert walkable is not None
    steps = 0
    for before, after in zip(frames, frames[1:]):
        a, b = pedestrians(before), pedestrians(after)
        both = [i for i in b if i in a]
        for i in both:  # no step faster than 2.5 m/s
            assert np.linalg.norm(b[i] - a[i]) / spec.control_dt <= MAX_STEP_SPEED + 1e-6, i
            steps += 1
        # nobody who was inside the walkable area leaves it
        inside_before = [i for i in both if walkable.clearance_at(a[i][None])[0] >= 0]
        if inside_before:
            assert (walkable.clearance_at(np.array([b[i] for i in inside_before])) >= -1e-6).all()
        # no overlap above 0.1 m is made (SUMO may insert a walker on top of another: that one may only shrink)
        for n, i in enumerate(both):
            for j in both[n + 1:]:
                ov_before = 2 * BODY_RADIUS - np.linalg.norm(a[i] - a[j])
                ov_after = 2 * BODY_RADIUS - np.linalg.norm(b[i] - b[j])
                assert ov_after <= max(MAX_OVERLAP, ov_before) + 1e-6, (i, j, ov_before, ov_after)
    assert steps > 100  # the run had walkers to check


def closest_to_robot(spec, frames):
    dmin = np.inf
    for f in frames:
        p = np.array(list(pedestrians(f).values()))
        if len(p):
            r = f.robot
            body = np.array([[[r[0], r[1], r[2], r[3], spec.robot_length, spec.robot_width]]])
            dmin = min(dmin, float(vehicle_distance(p, body).min()))
    return dmin


def test_walkers_keep_clear_of_the_robot_unlike_the_vehicle_blind_model():
    # oncoming_group: three walkers head straight at the robot in a shared corridor
    spec, reactive, _ = episode("oncoming_group", 1, 60)
    _, blind, _ = episode("oncoming_group", 1, 60, model=make_model("reactive-blind"))
    assert closest_to_robot(spec, blind) < 0.1  # they walk into it
    assert closest_to_robot(spec, reactive) > 0.3


def test_pedestrians_option_checks():
    spec = with_pedestrians(get_scenario("crosswalk"), "reactive")
    assert spec.pedestrians == "reactive"
    with pytest.raises(UserError, match="unknown pedestrian model"):
        with_pedestrians(spec, "jupedsim")
    with pytest.raises(UserError, match="unknown pedestrian model"):
        SumoSimulator(pedestrians="social")


def test_batch_names_the_crowd_calibration_of_reactive_scenarios(tmp_path):
    from sumo_crowd.cli import build_parser
    from sumo_crowd.commands.batch import config_from_args
    from sumo_crowd.crowd.social_force import PARAMS_FILE
    from sumo_crowd.fileio import file_sha256

    argv = ["batch", "--scenarios", "crosswalk", "--planners", "straight", "--episodes", "1", "--out", str(tmp_path / "b")]
    _, _, info = config_from_args(build_parser().parse_args(argv + ["--pedestrians", "reactive"]))
    assert info["crosswalk"]["crowd_params"] == str(PARAMS_FILE)
    assert info["crosswalk"]["crowd_params_sha256"] == file_sha256(PARAMS_FILE)
    _, _, info = config_from_args(build_parser().parse_args(argv + ["--pedestrians", "striping"]))
    assert "crowd_params_sha256" not in info["crosswalk"]  # SUMO's own walkers: no calibration involved
