"""SumoSimulator on the bundled scenarios, libsumo and traci.

libsumo holds one simulation per process, so every libsumo check runs in a fresh interpreter
(``_run``); the traci backend (a SUMO subprocess) runs in the pytest process.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from planner.types import Action, PEDESTRIAN, VEHICLE
from sumo_crowd.errors import SimulationError, UserError
from sumo_crowd.worlds.sumo.scenarios import get_scenario
from sumo_crowd.worlds.sumo import make_simulator
from sumo_crowd.worlds.base import Frame, Simulator

PRELUDE = """
import json, numpy as np
from planner.types import Action
from sumo_crowd.worlds.sumo.scenarios import get_scenario
from sumo_crowd.worlds.sumo import make_simulator
def frames(sim, spec, seed, n, actions=((0.05, 0.0),), **kw):
    out = [sim.start(spec, seed, **kw)]
    for k in range(n):
        a = actions[k % len(actions)]
        sim.apply(Action(*a))
        out.append(sim.advance())
    return out
def dump(f):
    return {"t": f.t, "robot": [float(v) for v in f.robot], "ids": list(f.ids),
            "pos": f.pos.round(9).tolist(), "vel": f.vel.round(9).tolist(), "kind": f.kind.tolist()}
"""


def _run(body: str, timeout: float = 120) -> dict:
    code = PRELUDE + textwrap.dedent(body)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_every_bundled_scenario_starts_and_steps():
    out = _run("""
        from sumo_crowd.worlds.sumo.scenarios import BUNDLED
        res = {}
        sim = make_simulator("libsumo")
        for name, spec in BUNDLED.items():
            fs = frames(sim, spec, 1, 40)
            res[name] = {"agents": max(len(f.ids) for f in fs),
                         "moved": float(np.hypot(*(fs[-1].robot[:2] - fs[0].robot[:2]))),
                         "t": fs[-1].t, "finite": bool(all(np.isfinite(f.pos).all() for f in fs))}
            sim.close()
        print(json.dumps(res))
    """)
    assert len(out) == 5
    for name, r in out.items():
        assert r["agents"] > 0, name
        assert r["finite"], name
        assert r["t"] == pytest.approx(40 * 0.2), name
        assert r["moved"] > 1.0, name  # the robot moved


def test_same_seed_same_trajectories_and_demand_without_robot():
    out = _run("""
        spec = get_scenario("crosswalk")
        sim = make_simulator("libsumo")
        acts = ((0.05, 0.0), (0.05, 0.1), (0.0, -0.1), (-0.01, 0.0))
        a = [dump(f) for f in frames(sim, spec, 5, 60, acts)]
        s1 = sim.stats(); sim.close()
        b = [dump(f) for f in frames(sim, spec, 5, 60, acts)]
        sim.close()
        c = [dump(f) for f in frames(sim, spec, 6, 60, acts)]
        sim.close()
        d = [dump(f) for f in frames(sim, spec, 5, 60, acts, with_robot=False)]
        s2 = sim.stats(); sim.close()
        print(json.dumps({"same": a == b, "other_seed_differs": a != c, "no_robot": d[-1]["robot"],
                          "ids_a": sorted({i for f in a for i in f["ids"]}), "ids_d": sorted({i for f in d for i in f["ids"]}),
                          "n": [s1["n_pedestrians"], s2["n_pedestrians"], s1["n_cars"], s2["n_cars"]]}))
    """)
    assert out["same"]
    assert out["other_seed_differs"]
    assert np.isnan(out["no_robot"]).all()
    assert out["ids_a"] == out["ids_d"]  # identical demand with and without the robot
    assert out["n"][0] == out["n"][1] and out["n"][2] == out["n"][3]


def test_robot_is_where_the_unicycle_and_moveToXY_put_it():
    out = _run("""
        import math
        from planner.kinematics import unicycle_step
        spec = get_scenario("shared_space")
        sim = make_simulator("libsumo")
        f = sim.start(spec, 2)
        state = f.robot.copy(); err = 0.0; sumo_err = 0.0
        for k in range(30):
            a = Action(0.05, 0.05 if k < 15 else -0.05)
            state = unicycle_step(state, a.accel, a.yaw, spec.control_dt, spec.v_max)
            sim.apply(a); f = sim.advance()
            err = max(err, float(np.abs(f.robot - state).max()))
            x, y = sim.handle.vehicle.getPosition("robot")  # front bumper, as SUMO reports it
            h = f.robot[2]; half = spec.robot_length / 2
            sumo_err = max(sumo_err, math.hypot(x - half * math.cos(h) - f.robot[0], y - half * math.sin(h) - f.robot[1]))
        speed = sim.handle.vehicle.getSpeed("robot")
        print(json.dumps({"err": err, "sumo_err": sumo_err, "speed": speed, "v": float(f.robot[3]),
                          "moved": float(np.hypot(*(f.robot[:2] - np.array(spec.robot_start[:2]))))}))
        sim.close()
    """)
    assert out["err"] < 1e-9
    assert out["sumo_err"] < 1e-3
    assert out["moved"] > 0.5
    assert out["speed"] == pytest.approx(out["v"], abs=1e-6)  # SUMO's agents see it moving


def test_second_concurrent_libsumo_start_fails_clearly():
    out = _run("""
        from sumo_crowd.worlds.sumo.simulator import LibsumoBusyError
        spec = get_scenario("oncoming_group")
        first = make_simulator("libsumo"); first.start(spec, 1)
        second = make_simulator("libsumo")
        try:
            second.start(get_scenario("crosswalk"), 1); msg = None
        except LibsumoBusyError as exc:
            msg = str(exc)
        f = first.advance()  # the first run is intact
        first.close()
        f2 = second.start(get_scenario("crosswalk"), 1)  # and after closing, the second may start
        second.close(); second.close()
        print(json.dumps({"msg": msg, "step": f.step, "t2": f2.t}))
    """)
    assert out["msg"] and "libsumo" in out["msg"] and "traci" in out["msg"]
    assert out["step"] == 1 and out["t2"] == 0.0


def test_sumo_driver_mode_reaches_the_goal():
    out = _run("""
        spec = get_scenario("crosswalk")
        sim = make_simulator("libsumo")
        f = sim.start(spec, 4, robot_mode="sumo")
        best = 1e9
        for _ in range(int(spec.time_limit_s / spec.control_dt)):
            f = sim.advance()
            best = min(best, float(np.hypot(*(f.robot[:2] - sim.goal))))
            if best < spec.goal_tolerance: break
        print(json.dumps({"best": best, "tol": spec.goal_tolerance}))
        sim.close()
    """)
    assert out["best"] < out["tol"]


def test_end_of_the_robots_route_is_seen_by_both_readers_at_the_same_step():
    # sumo driver mode: SUMO ends the robot's route past the goal; the direct reader asks SUMO's
    # arrivals after each step, the subscription reader gets them with the step's results
    out = _run("""
        from sumo_crowd.worlds.sumo.simulator import SumoSimulator
        spec = get_scenario("crosswalk")
        res = {}
        for direct in (True, False):
            sim = SumoSimulator("libsumo", direct_reads=direct)
            sim.start(spec, 4, robot_mode="sumo")
            step = None
            for k in range(int(spec.time_limit_s / spec.control_dt)):
                f = sim.advance()
                if sim.robot.arrived:
                    step = k
                    break
            res[str(direct)] = {"step": step, "speed": float(f.robot[3])}
            sim.close()
        print(json.dumps(res))
    """)
    assert out["True"]["step"] is not None and out["True"] == out["False"]
    assert out["True"]["speed"] == 0.0


def test_libsumo_death_mid_episode_is_a_simulation_error():
    out = _run("""
        import libsumo
        from sumo_crowd.errors import SimulationError
        sim = make_simulator("libsumo")
        sim.start(get_scenario("crosswalk"), 1)
        libsumo.close()  # SUMO goes away under the simulator's feet
        try:
            sim.advance(); msg = None
        except SimulationError as exc:
            msg = str(exc)
        print(json.dumps({"msg": msg, "closed": sim.handle is None}))
    """)
    assert out["msg"] and "SUMO failed" in out["msg"]
    assert out["closed"]


# -- traci backend (in this process) -----------------------------------------------------------

def test_traci_backend_matches_libsumo():
    spec = get_scenario("mixed_traffic")
    sim = make_simulator("traci")
    n = 60
    assert isinstance(sim, Simulator)
    try:
        frames = [sim.start(spec, 3)]
        for _ in range(n):
            sim.apply(Action(0.05, 0.0))
            frames.append(sim.advance())
        stats = sim.stats()
    finally:
        sim.close()
    assert all(isinstance(f, Frame) for f in frames)
    assert sim.goal.tolist() == list(spec.goal) and sim.robot_spec.length == spec.robot_length
    kinds = {int(k) for f in frames for k in f.kind}
    assert PEDESTRIAN in kinds and VEHICLE in kinds
    assert "car_time_loss_s" in stats
    lib = _run("""
        sim = make_simulator("libsumo")
        fs = frames(sim, get_scenario("mixed_traffic"), 3, 60)
        print(json.dumps(dump(fs[-1]))); sim.close()
    """)
    last = frames[-1]
    assert lib["ids"] == list(last.ids)
    np.testing.assert_allclose(np.array(lib["pos"]).reshape(-1, 2), last.pos, atol=1e-6)
    np.testing.assert_allclose(lib["robot"], last.robot, atol=1e-9)


def test_traci_sumo_death_is_a_simulation_error_and_closes():
    sim = make_simulator("traci")
    sim.start(get_scenario("crosswalk"), 1)
    sim.advance()
    sim._proc.kill()
    with pytest.raises(SimulationError, match="SUMO failed"):
        sim.advance()
    assert sim.handle is None
    sim.close()  # idempotent


def test_cars_are_vehicles_with_their_size():
    sim = make_simulator("traci")
    try:
        sim.start(get_scenario("crosswalk"), 2)
        seen = None
        for _ in range(150):
            f = sim.advance()
            cars = f.kind == VEHICLE
            if cars.any():
                seen = f
                break
        assert seen is not None
        np.testing.assert_allclose(seen.size[seen.kind == VEHICLE][0], [4.3, 1.8])
        assert "robot" not in seen.ids
    finally:
        sim.close()


def test_bad_backend_and_goal_off_network():
    with pytest.raises(UserError, match="libsumo"):
        make_simulator("nope")
    sim = make_simulator("traci")
    with pytest.raises(UserError, match="off the network"):
        sim.start(get_scenario("crosswalk").with_options(goal=(0.0, 60.0)), 1)
    sim.close()


def test_robot_step_is_the_planner_unicycle():
    from planner.kinematics import unicycle_step
    from sumo_crowd.worlds.sumo.robot import step_state

    rng = np.random.default_rng(0)
    for _ in range(200):
        st = np.array([*rng.uniform(-20, 20, 2), rng.uniform(-np.pi, np.pi), rng.uniform(0, 2)])
        a, y = rng.uniform(-0.1, 0.1), rng.uniform(-0.5, 0.5)
        np.testing.assert_allclose(step_state(st, a, y, 0.2, 2.0), unicycle_step(st, a, y, 0.2, 2.0), atol=1e-12)
