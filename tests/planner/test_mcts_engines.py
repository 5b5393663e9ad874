"""The compiled engine (numba) grows the same tree as the numpy reference: identical selections at every
iteration, identical structure and visits, rewards and states within 1e-9, across configurations."""

from dataclasses import replace

import numpy as np
import pytest
from mcts_testkit import junction_map, make_obs

from planner.cost import CostWeights
from planner.road.drivable import DrivableMap, Lane
from planner.road.map_cost import RoadCost
from planner.mcts.search import MCTS, SearchConfig
from planner.mcts.planner import MCTSPlanner, PlannerConfig
from planner.types import PEDESTRIAN, VEHICLE, ActionSet, Gaussians, PlannerContext, RobotSpec

ROBOT_SET = ActionSet.for_robot(1.0, 2.0, 0.2)  # the SUMO robot's action set
RECT = RobotSpec()
DISC = RobotSpec.disc(0.4, 2.0, 0.2)
CAR = RobotSpec(length=5.0, width=2.0, v_max=10.0, dt=0.2)


class ReactivePredictor:
    """Agents walk on at their velocity and step aside from the robot's motion; sigma grows, rho != 0.
    Pure numpy, deterministic (a stand-in for the RNN with every Gaussian field exercised)."""

    name = "reactive"

    def root(self, obs):
        pos = np.asarray(obs.agent_pos, float)[None]
        vel = np.asarray(obs.agent_vel, float)[None]
        return {"pos": pos.copy(), "vel": vel.copy(), "depth": np.zeros(1)}

    def make_pool(self, capacity, root):
        n = root["pos"].shape[1]
        pool = {"pos": np.zeros((capacity, n, 2)), "vel": np.zeros((capacity, n, 2)), "depth": np.zeros(capacity)}

        class Pool:
            def read(self, nodes):
                return {k: v[nodes] for k, v in pool.items()}

            def write(self, nodes, states):
                for k, v in pool.items():
                    v[nodes] = states[k]

        p = Pool()
        p.write(np.array([0]), root)
        return p

    def step(self, states, robot_now, robot_next):
        pos, vel, depth = states["pos"], states["vel"], states["depth"] + 1
        away = pos - robot_next[:, None, :]
        dist = np.maximum(np.linalg.norm(away, axis=-1, keepdims=True), 0.3)
        vel = vel + 0.2 * away / dist**3
        pos = pos + vel * 0.2
        sigma = np.stack([0.1 + 0.05 * depth, 0.12 + 0.04 * depth], axis=-1)[:, None, :] * np.ones_like(pos)
        rho = 0.3 * np.tanh(vel[..., 0] * vel[..., 1])
        return {"pos": pos, "vel": vel, "depth": depth}, Gaussians(pos, sigma, rho)


def crowd(spec):
    agents = [(2.5, 1.5, 0.1, -0.9), (3.5, -2.0, -0.2, 1.0), (5.0, 0.4, -0.6, 0.0), (1.6, -1.1, 0.0, 0.3),
              (7.0, 2.5, 0.0, -1.2)]
    return make_obs(agents, robot=(0, 0, 0.1, 1.2), goal=(12, 1), spec=spec)


def traffic(spec):
    """Two cars (4.5 x 1.8, one crossing at an angle) and a pedestrian."""
    obs = make_obs([(6.0, 2.6, -3.0, -0.5), (4.0, -3.0, 0.0, 2.5), (2.2, 1.0, 0.0, -0.8)], robot=(0, 0, 0.0, 1.5),
                   goal=(15, 0), spec=spec)
    kind = np.array([VEHICLE, VEHICLE, PEDESTRIAN], dtype=np.int8)
    size = np.array([[4.5, 1.8], [4.5, 1.8], [0.6, 0.6]])
    heading = np.arctan2(obs.agent_vel[:, 1], obs.agent_vel[:, 0])
    return replace(obs, agent_kind=kind, agent_size=size, agent_heading=heading)


JUNCTION = junction_map()


def junction(x0):
    """A car (the robot) at x0 on an eastbound road through a junction (x 0..12) that a northbound stream
    crosses at x = 6 (planner/road/junction_gap.py: before the stop line, or inside the junction)."""
    def make(spec):
        obs = make_obs([(6.0, -14.0, 0.0, 8.0), (6.0, -45.0, 0.0, 9.0), (25.0, 0.0, 5.0, 0.0)],
                       robot=(x0, 0, 0.0, 6.0), goal=(40, 0), spec=spec)
        size = np.full((3, 2), [4.5, 1.8])
        return replace(obs, map=JUNCTION, agent_kind=np.full(3, VEHICLE, dtype=np.int8), agent_size=size,
                       agent_heading=np.arctan2(obs.agent_vel[:, 1], obs.agent_vel[:, 0]))

    make.__name__ = f"junction_{x0:g}"
    return make


def empty(spec):
    return make_obs([], robot=(0, 0, 0.0, 0.5), goal=(6, 2), spec=spec)


def two_way(centre, width):
    """Directed lanes: eastbound centred on y = ``centre``, westbound north of it, ``width`` each."""
    return DrivableMap.from_shapes([Lane(np.array([[-10.0, centre], [30.0, centre]]), width),
                                    Lane(np.array([[30.0, centre + width], [-10.0, centre + width]]), width)],
                                   resolution=0.2)


# maps whose trees below hold off-road nodes (reward 0, terminal) near the road's south edge, wrong-way
# nodes (lane cost: the goal lies in the westbound lane) and a root already off the map (recovery cost)
EDGE, EDGE_DISC, WRONG_WAY = two_way(0.6, 2.8), two_way(1.0, 3.0), two_way(-0.5, 1.8)
STRIP = DrivableMap.from_shapes([Lane(np.array([[-10.0, 0.3], [30.0, 0.3]]), 2.4, directed=False)], resolution=0.2)


def on_road(scene, drivable):
    def make(spec):
        return replace(scene(spec), map=drivable)

    make.__name__ = f"{scene.__name__}_on_road"
    return make


def off_strip(spec):
    """The robot's body partly off the narrow strip (the root's clearance < 0)."""
    return replace(crowd(spec), robot=np.array([0.0, -0.6, 0.1, 1.2]), map=STRIP)


CASES = {
    "k40-defaults-peds-rect": (dict(k=40), crowd, RECT, 14),
    "k40-defaults-traffic-rect": (dict(k=40), traffic, RECT, 14),
    "k40-defaults-traffic-disc": (dict(k=40), traffic, DISC, 12),
    "k5-plain-uct-peds": (dict(k=5, widen=None, normalise=False), crowd, RECT, 30),
    "k1-random-order-disc": (dict(k=1, prior=False), crowd, DISC, 60),
    "k5-no-ics-sef2-traffic": (dict(k=5, ics=False, sef="sef2"), traffic, RECT, 30),
    "k40-no-virtual-loss-floor": (dict(k=40, virtual_loss=False, weights=CostWeights(sigma_floor=(0.1, 0.05))),
                                  crowd, RECT, 12),
    "k40-bare-sef2-traffic-disc": (dict(k=40, virtual_loss=False, normalise=False, prior=False, widen=None,
                                        sef="sef2"), traffic, DISC, 10),
    "k5-no-ics-sef2-w4-traffic": (dict(k=5, ics=False, sef="sef2", sef2_accel_weight=4.0), traffic, RECT, 30),
    "k40-sef2-w0.3-peds-rect": (dict(k=40, sef="sef2", sef2_accel_weight=0.3), crowd, RECT, 14),
    "k12-ics-terminal-no-ttc": (dict(k=12, ics_terminal=True, ttc_weight=0.0), crowd, RECT, 25),
    "k40-shallow-revisits": (dict(k=40, max_depth=2, widen=(2.0, 0.25)), crowd, RECT, 12),
    "k40-no-agents": (dict(k=40), empty, RECT, 10),
    "k40-map-edge-peds-rect": (dict(k=40), on_road(crowd, EDGE), RECT, 14),
    "k40-map-wrong-way-peds-rect": (dict(k=40), on_road(crowd, WRONG_WAY), RECT, 14),
    "k12-map-edge-traffic-disc": (dict(k=12, sef="sef2"), on_road(traffic, EDGE_DISC), DISC, 25),
    "k40-map-root-off-strip": (dict(k=40), off_strip, RECT, 12),
    "k40-gap-traffic-rect": (dict(k=40, gap_weight=10.0, gap_s=1.0), traffic, RECT, 14),
    "k12-gap-map-traffic-disc": (dict(k=12, gap_weight=4.0), on_road(traffic, EDGE_DISC), DISC, 25),
    "k40-route-map-peds-rect": (dict(k=40, route_weight=2.0, route_deadband=0.2), on_road(crowd, EDGE), RECT, 14),
    "k40-junction-gap-car": (dict(k=40, junction_gap_weight=2.0), junction(-14.0), CAR, 14),
    "k12-junction-escape-car": (dict(k=12, junction_gap_weight=2.0, junction_escape=True), junction(2.0), CAR, 25),
}


def _pair(cfg, obs, spec, seed=7, action_set=ROBOT_SET):
    pred = ReactivePredictor()
    out = []
    for engine in ("numpy", "numba"):
        m = MCTS(pred, SearchConfig(iterations=50, engine=engine, **cfg), action_set, spec)
        m.start(obs, np.random.default_rng(seed))
        out.append(m)
    return out


def assert_same_tree(a, b):
    ta, tb = a._run.tree, b._run.tree
    n = ta.size
    assert tb.size == n
    for name in ("parent", "action", "depth", "children", "kids", "n_children", "untried", "avail", "terminal",
                 "ancestors"):
        np.testing.assert_array_equal(getattr(ta, name)[:n], getattr(tb, name)[:n], err_msg=name)
    np.testing.assert_array_equal(ta.visits[:n], tb.visits[:n])
    for name in ("value_sum", "reward", "robot", "agent_mu", "agent_sigma", "agent_rho", "agent_vel"):
        np.testing.assert_allclose(getattr(ta, name)[:n], getattr(tb, name)[:n], rtol=0, atol=1e-9, err_msg=name)


@pytest.mark.parametrize("case", list(CASES))
def test_numba_engine_grows_the_numpy_tree(case):
    cfg, scene, spec, iterations = CASES[case]
    a, b = _pair(cfg, scene(spec), spec)
    for it in range(iterations):
        sa, sb = a.select(), b.select()
        for x, y in zip(sa, sb):
            np.testing.assert_array_equal(x, y, err_msg=f"selection differs at iteration {it}")
        ga, gb = a.iterate(), b.iterate()
        assert ga == gb
        if ga < 0:
            break
    assert_same_tree(a, b)
    tree = a._run.tree
    assert tree.size > min(iterations * cfg["k"] // 2, 40)  # the comparison covered a real tree
    ra, rb = a.result(iterations, 0, 0.0), b.result(iterations, 0, 0.0)
    assert ra.action_index == rb.action_index and ra.plan_actions.tolist() == rb.plan_actions.tolist()


def test_cases_exercise_unsafe_overlapping_and_revisited_nodes():
    """The scenes are hard enough that the compared trees hold the rare branches: braking-test failures
    (reward scaled below 0.05), overlaps (reward 0, terminal) and depth-limited revisits."""
    a, _ = _pair(CASES["k12-ics-terminal-no-ttc"][0], crowd(RECT), RECT)
    for _ in range(25):
        a.iterate()
    t = a._run.tree
    n = t.size
    assert (t.terminal[:n] & (t.reward[:n] == 0.0)).any()
    assert ((t.reward[:n] > 0) & (t.reward[:n] < 0.05)).any()
    a, _ = _pair(CASES["k40-shallow-revisits"][0], crowd(RECT), RECT)
    for _ in range(12):
        a.iterate()
    t = a._run.tree
    assert t.visits[0] > t.size  # leaves were backed up again


@pytest.mark.parametrize("case, offroad, priced", [("k40-map-edge-peds-rect", True, False),
                                                   ("k12-map-edge-traffic-disc", True, False),
                                                   ("k40-map-wrong-way-peds-rect", False, True),
                                                   ("k40-map-root-off-strip", True, True)])
def test_map_cases_exercise_offroad_and_lane_cost_nodes(case, offroad, priced):
    """The map cases' trees hold off-road nodes (scored like overlaps: reward 0, terminal, no children)
    and/or nodes that pay a map cost (wrong way, or still off the map after a root off it)."""
    cfg, scene, spec, iterations = CASES[case]
    obs = scene(spec)
    a, _ = _pair(cfg, obs, spec)
    for _ in range(iterations):
        a.iterate()
    t = a._run.tree
    n = t.size
    terms = RoadCost(obs.map, spec, obs.robot).terms(t.robot[1:n])
    off = terms.offroad
    assert off.any() == offroad and (~off).any()
    assert (t.reward[1:n][off] == 0.0).all() and t.terminal[1:n][off].all() and (t.untried[1:n][off] == 0).all()
    assert (terms.cost[~off] > 0.0).any() == priced
    if not offroad:
        return
    # without the map the same search keeps the off-road nodes alive
    m = MCTS(ReactivePredictor(), SearchConfig(iterations=50, use_map=False, **cfg), ROBOT_SET, spec)
    m.start(obs, np.random.default_rng(7))
    for _ in range(iterations):
        m.iterate()
    tm = m._run.tree
    off_m = RoadCost(obs.map, spec, obs.robot).terms(tm.robot[1:tm.size]).offroad
    assert (tm.reward[1:tm.size][off_m] > 0.0).any()


def test_planner_defaults_to_the_numba_engine_and_decides_like_numpy():
    obs = traffic(RECT)
    acts = []
    for engine in (None, "numpy"):
        kw = {} if engine is None else {"engine": engine}
        p = MCTSPlanner(ReactivePredictor(), PlannerConfig(k=40, iterations=15, **kw))
        p.reset(PlannerContext(goal=obs.goal, robot_spec=RECT, action_set=ROBOT_SET), seed=3)
        acts.append([p.plan(obs).index for _ in range(3)])
        if engine is None:
            assert p.config.engine == "numba" and p._search._engine is not None
    assert acts[0] == acts[1]


def test_unknown_engine_is_rejected():
    with pytest.raises(ValueError, match="engine"):
        SearchConfig(engine="cuda")
