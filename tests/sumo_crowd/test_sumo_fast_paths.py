"""The fast paths of the SUMO world give exactly what the plain formulations give.

* libsumo direct getters == TraCI subscriptions (every Frame field, bit for bit);
* the Observer (re-laid-out ring buffer, slices, ``take``) == a naive per-agent reference;
* the robot's per-sub-step placement == the unicycle interpolation written out;
* ``maybe_close`` == its definition (any agent's centre within the bounding-circle reach).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap

import numpy as np

from planner.types import PED_RADIUS, PEDESTRIAN, VEHICLE, Action, RobotSpec
from sumo_crowd.episode.observe import Observer
from sumo_crowd.episode.collisions import maybe_close
from sumo_crowd.worlds.base import Frame


def test_libsumo_direct_reads_equal_subscription_reads():
    code = textwrap.dedent("""
        import json
        from planner.types import ActionSet
        from sumo_crowd.worlds.sumo.scenarios import get_scenario
        from sumo_crowd.worlds.sumo.simulator import SumoSimulator
        aset = ActionSet()
        def run(spec, direct, mode):
            sim = SumoSimulator("libsumo", direct_reads=direct)
            fs = [sim.start(spec, 1, robot_mode=mode)]
            for k in range(40):
                sim.apply(aset.action((7 * k) % len(aset)))
                fs.append(sim.advance())
            st = sim.stats()
            sim.close()
            return [(f.t, f.step, f.robot.tolist(), list(f.ids), f.kind.tolist(), f.pos.tolist(), f.vel.tolist(),
                     f.heading.tolist(), f.size.tolist()) for f in fs], st
        out = {}
        spec = get_scenario("mixed_traffic").with_options(ped_count=(12, 12), ped_depart_window_s=(0.0, 3.0))
        for mode in ("planner", "sumo"):
            a, sa = run(spec, True, mode)
            b, sb = run(spec, False, mode)
            out[mode] = {"equal": a == b, "stats_equal": repr(sa) == repr(sb), "frames": len(a),
                         "max_agents": max(len(f[3]) for f in a), "vehicles": max(f[4].count(1) for f in a)}
        print(json.dumps(out))
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    for mode, r in out.items():
        assert r["frames"] == 41, mode
        assert r["max_agents"] >= 10 and r["vehicles"] >= 1, (mode, r)  # a scene worth comparing
        assert r["equal"] and r["stats_equal"], (mode, r)


# -- Observer against a naive reference -------------------------------------------------------


def _frame(step, robot, agents):
    """agents: list of (id, x, y); kind from the id's first letter."""
    ids = tuple(a[0] for a in agents)
    n = len(ids)
    pos = np.array([[a[1], a[2]] for a in agents], float).reshape(-1, 2)
    kind = np.array([VEHICLE if i.startswith("v") else PEDESTRIAN for i in ids], np.int8)
    vel = np.arange(2 * n, dtype=float).reshape(n, 2)
    heading = np.linspace(-1.0, 1.0, n)
    size = np.where(kind[:, None] == VEHICLE, [4.3, 1.8], [0.6, 0.6]).astype(float).reshape(-1, 2)
    return Frame(0.2 * step, step, np.asarray(robot, float), ids, kind, pos, vel, heading, size)


def _reference(frames, radius, h):
    """Observation fields per frame, computed the slow obvious way."""
    seen: dict[str, list] = {}
    robot_hist: list = []
    out = []
    for k, f in enumerate(frames):
        for aid in seen:
            seen[aid].append([np.nan, np.nan])
        for i, aid in enumerate(f.ids):
            if aid not in seen:
                seen[aid] = [[np.nan, np.nan]] * k + [[np.nan, np.nan]]
            seen[aid][-1] = list(f.pos[i])
        robot_hist.append(list(f.robot[:2]))
        if np.all(np.isfinite(f.robot[:2])):
            sel = [i for i in range(len(f.ids)) if np.sum((f.pos[i] - f.robot[:2]) ** 2) <= radius**2]
        else:
            sel = list(range(len(f.ids)))

        def last(seq):
            seq = [[np.nan, np.nan]] * max(0, h - len(seq)) + list(seq)
            return np.array(seq[-h:], float)

        out.append({
            "ids": tuple(f.ids[i] for i in sel),
            "kind": f.kind[sel], "pos": f.pos[sel], "vel": f.vel[sel], "heading": f.heading[sel], "size": f.size[sel],
            "hist": np.array([last(seen[f.ids[i]]) for i in sel]).reshape(len(sel), h, 2),
            "robot_hist": last(robot_hist),
        })
    return out


def test_observer_equals_naive_reference_as_agents_come_go_and_reorder():
    rng = np.random.default_rng(7)
    pool = [f"p{i}" for i in range(9)] + ["v1", "v2"]
    frames = []
    present = set(pool[:4])
    for k in range(45):
        if k % 4 == 0:  # agents appear and vanish (and come back)
            flip = rng.choice(pool, size=3, replace=False)
            present ^= set(flip.tolist())
        order = sorted(present) if k % 3 else list(rng.permutation(sorted(present)))  # sometimes reordered
        robot = [np.nan, np.nan, 0.0, 0.0] if k in (10, 11) else [rng.uniform(-2, 2), 0.0, 0.0, 1.0]
        spread = 2.0 if k % 4 == 1 else 8.0  # some frames with everyone in range
        agents = [(a, rng.uniform(-spread, spread), rng.uniform(-spread, spread)) for a in order]
        frames.append(_frame(k, robot, agents))
    ob = Observer(sensing_radius=6.0, history=5, capacity=2)
    ref = _reference(frames, 6.0, 5)
    partial = full = 0
    for f, r in zip(frames, ref):
        o = ob.observe(f, goal=np.array([3.0, 4.0]))
        o.validate()
        assert o.agent_ids == r["ids"]
        partial += 0 < len(o.agent_ids) < len(f.ids)
        full += len(o.agent_ids) == len(f.ids)
        for got, want in [(o.agent_kind, r["kind"]), (o.agent_pos, r["pos"]), (o.agent_vel, r["vel"]),
                          (o.agent_heading, r["heading"]), (o.agent_size, r["size"]),
                          (o.agent_history, r["hist"]), (o.robot_history, r["robot_hist"])]:
            assert got.dtype == want.dtype and got.shape == want.shape
            np.testing.assert_array_equal(got, want)
        # the observation owns its arrays: scribbling on it changes neither the frame nor the history
        pos_before = f.pos.copy()
        for arr in (o.agent_pos, o.agent_vel, o.agent_size, o.agent_heading, o.agent_history, o.robot_history, o.goal):
            arr[...] = 99.0
        np.testing.assert_array_equal(f.pos, pos_before)
    assert partial > 5 and full > 5  # both the sensed-subset and the everyone-sensed paths ran
    for aid in pool:  # history_of agrees with the reference's last window
        want = ref[-1]
        if aid in frames[-1].ids and aid in want["ids"]:
            np.testing.assert_array_equal(ob.history_of(aid), want["hist"][want["ids"].index(aid)])


# -- robot placement ----------------------------------------------------------------------------


class _RecordingVehicle:
    def __init__(self):
        self.moves, self.speeds = [], []

    def moveToXY(self, vid, edge, lane, x, y, angle, keep_route, match):
        self.moves.append((x, y, angle))

    def setPreviousSpeed(self, vid, v):
        self.speeds.append(v)


class _RecordingSim:
    def __init__(self):
        self.vehicle = _RecordingVehicle()


def _front(x, y, h, v, half):
    """moveToXY x, y, angle and the speed set for a robot centre pose (SUMO places the front bumper)."""
    from sumo_crowd.worlds.sumo.robot import sumo_angle

    return (x + half * math.cos(h), y + half * math.sin(h), sumo_angle(h), v)


def test_robot_substep_placement_is_the_interpolated_unicycle():
    from sumo_crowd.worlds.sumo.demand import net_for
    from sumo_crowd.worlds.sumo.robot import RobotController, step_state
    from sumo_crowd.worlds.sumo.scenarios import get_scenario

    spec = get_scenario("shared_space").with_options(sumo_step=0.05)  # 4 sub-steps per control step
    rc = RobotController(None, spec, net_for(spec), "planner")
    rc.sim = _RecordingSim()
    n, half = spec.steps_per_control, 0.5 * spec.robot_length
    assert n == 4
    state = rc.state.copy()
    expect = []
    for a in [Action(0.05, 0.3), Action(-0.01, -0.2), Action(0.0, 0.0), Action(0.05, 0.35)]:
        rc.apply(a)
        prev, state = state, step_state(state, a.accel, a.yaw, spec.control_dt, spec.v_max)
        np.testing.assert_array_equal(rc.state, state)
        for k in range(1, n + 1):
            rc.before_substep()
            f = k / n
            x, y = prev[0] + f * (state[0] - prev[0]), prev[1] + f * (state[1] - prev[1])
            expect.append(_front(float(x), float(y), float(state[2]), float(state[3]), half))
    rc.before_substep()  # no control step pending: held at the state
    expect.append(_front(*(float(c) for c in state), half))
    got = [(*m, v) for m, v in zip(rc.sim.vehicle.moves, rc.sim.vehicle.speeds)]
    assert got == expect  # exact: same floating-point operations


# -- maybe_close --------------------------------------------------------------------------------


def test_maybe_close_equals_its_definition():
    rng = np.random.default_rng(3)
    spec = RobotSpec()
    hits = 0
    for k in range(400):
        n = int(rng.integers(1, 12))
        size = np.where(rng.random((n, 1)) < 0.3, [4.3, 1.8], [0.6, 0.6]).astype(float)
        pos = rng.uniform(-6, 6, (n, 2))
        if k % 7 == 0:
            pos[0] = np.nan  # a NaN agent never counts as close
        robot = np.array([*rng.uniform(-3, 3, 2), rng.uniform(-3, 3), 1.0])
        ids = tuple(map(str, range(n)))
        f = Frame(0.0, k, robot, ids, np.zeros(n, np.int8), pos, np.zeros((n, 2)), np.zeros(n), size)
        agent_reach = max(0.5 * float(np.max(np.hypot(size[:, 0], size[:, 1]))), PED_RADIUS)
        reach = 0.5 * math.hypot(spec.length, spec.width) + agent_reach + 0.2
        want = bool(np.any(np.sum((pos - robot[:2]) ** 2, axis=1) <= reach**2 + 1e-12))
        got = maybe_close(f, spec)
        assert type(got) is bool and got == want
        hits += got
    assert 50 < hits < 350


def _frame_arrays_numpy(xy, angle_speed, half, n_ped):
    """The Frame's arrays by numpy's ufuncs (FrameBuilder's earlier code): the kernel's reference."""
    heading = angle_speed[0]
    np.subtract(270.0, heading, out=heading)
    np.remainder(heading, 360.0, out=heading)
    heading -= 180.0
    np.radians(heading, out=heading)
    vel = np.empty((len(xy), 2))
    np.cos(heading, out=vel[:, 0])
    np.sin(heading, out=vel[:, 1])
    xy[n_ped:] -= half[n_ped:] * vel[n_ped:]
    vel *= angle_speed[1][:, None]
    return vel


def test_frame_kernel_gives_numpys_bits():
    from sumo_crowd.worlds.sumo.frames import frame_kernel

    rng = np.random.default_rng(3)
    for trial in range(300):
        n = int(rng.integers(1, 30))
        n_ped = int(rng.integers(0, n + 1))
        xy = rng.uniform(-500.0, 500.0, (n, 2))
        angle_speed = np.stack([rng.uniform(0.0, 360.0, n), rng.uniform(0.0, 15.0, n)])
        angle_speed[0, : n // 2] = rng.choice([0.0, 90.0, 180.0, 270.0, 360.0, 1e-12, 359.9999999], n // 2)
        half = rng.uniform(0.5, 3.0, (n, 1))
        half[:n_ped] = 0.0
        x_ref, as_ref = xy.copy(), angle_speed.copy()
        vel_ref = _frame_arrays_numpy(x_ref, as_ref, half, n_ped)
        vel = np.empty((n, 2))
        frame_kernel(xy, angle_speed, half, n_ped, vel)
        assert np.array_equal(xy, x_ref) and np.array_equal(angle_speed, as_ref) and np.array_equal(vel, vel_ref), trial
