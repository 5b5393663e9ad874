"""Handing SUMO less work in the reactive world: each candidate's loop cost and whether it keeps behaviour.

    python benchmarks/reactive_handoff.py [--variants current,noninteracting,...] [--scenarios ...]
        [--seeds 0,1] [--steps 150] [--iterations 30] [--repeats 2] [--no-trajectories]
        [--save FILE | --against FILE]
    python benchmarks/reactive_handoff.py --calls

Candidates (``VARIANTS``), each a way of driving SUMO's walkers from the same crowd model:

* ``current``         the shipped code (``sumo_crowd/worlds/sumo/pedestrians.py``): ``person.moveToXY``
                      (keepRoute 3) for every walker at every SUMO sub-step, SUMO's ``striping`` model;
* ``noninteracting``  the same, with SUMO's ``--pedestrian.model nonInteracting`` (no striping work);
* ``tolerance``       moveToXY only for walkers the model moved more than ``TOLERANCE_M`` since their
                      last placement (SUMO's striping model walks the others that sub-step);
* ``once``            moveToXY at the control step's last sub-step only (SUMO walks them in between);
* ``hold``            SUMO's walking speed of each driven walker set to ``HOLD_SPEED`` (0.01 m/s;
                      ``person.setSpeed``) at first sight: SUMO's striping model then hardly walks it
                      after moveToXY placed it;
* ``hold_once``       ``hold`` and ``once``.

(``direct``, moveToXY through libsumo's extension function instead of its Python wrapper, was a candidate
too; it is shipped now, so ``current`` includes it.)

Loop cost: for each scenario and seed, the striping world and every candidate run the same demand with
the robot driving straight ahead, one after the other in this process, in rotated order, ``--repeats``
rounds; ``ratio`` = candidate / striping CPU time per control step (``apply`` + ``advance``), the median
over (scenario, seed, round); ``vs_current`` = candidate / current, likewise.

Behaviour: every candidate runs full episodes (``run_episode``, robot ``straight`` and ``mcts-cv`` at
``--iterations``, at most ``--steps`` control steps) and is compared with ``current`` row by row
(episode, step, agent): ``identical``, the largest position difference of walkers and of cars, the
outcomes that differ, and the checks of the reactive world on its own tracks: the fastest walker step
(m/s, limit 2.5), walker steps leaving the walkable area, new walker overlaps above 0.1 m, and contacts
of SUMO's cars with walkers (a walker's body overlapping a car's footprint: cars must yield).
``--calls``: instead, the CPU cost of one libsumo call per walker (us), on the walkers of a reactive
shared_space run after 20 control steps, each call repeated 200 times at the walker's own position:
``person.moveToXY`` as shipped, with keepRoute 2 (no route matching), a 5 m match threshold, its edge
given, and ``person.moveTo`` (lane and offset: cheaper, but it needs the lane, which the model does not
know, and cannot place a walker on a walking area's polygon); plus the next SUMO step's cost.

``--save FILE`` writes ``current``'s tracks (parquet) and outcomes (``FILE.json``); ``--against FILE``
compares ``current`` with such a file (e.g. written by the code before a change), as ``before``.
Final line: ``RESULT {json}``.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import json
import os
import time

import numpy as np

from planner.types import PED_RADIUS, Action
from sumo_crowd.crowd import MAX_OVERLAP, MAX_STEP_SPEED
from sumo_crowd.crowd.base import BODY_RADIUS
from sumo_crowd.crowd.forces import vehicle_distance
from sumo_crowd.worlds.sumo import simulator as simulator_module
from sumo_crowd.worlds.sumo.pedestrians import SumoPedestrians
from sumo_crowd.worlds.sumo.scenarios import get_scenario, scenario_names, with_pedestrians
from sumo_crowd.worlds.sumo.simulator import SumoSimulator

TOLERANCE_M = 0.1
HOLD_SPEED = 0.01
"""SUMO walking speed (m/s) of a held walker (0 crashes SUMO 1.28: segmentation fault in 4 of 5 scenarios)."""


class _Tolerance(SumoPedestrians):
    """moveToXY only where the model moved the walker more than TOLERANCE_M (x + y) since its last
    placement: the bound call skips the others."""

    def bind(self, api) -> None:
        placed, move = {}, api.person_move_to_xy

        def move_if_moved(pid, edge, x, y, angle, keep_route, threshold):
            last = placed.get(pid)
            if last is not None and abs(last[0] - x) + abs(last[1] - y) <= TOLERANCE_M:
                return
            move(pid, edge, x, y, angle, keep_route, threshold)
            placed[pid] = (x, y)

        super().bind(dataclasses.replace(api, person_move_to_xy=move_if_moved))


class _Once(SumoPedestrians):
    """moveToXY at the control step's last sub-step only (to the control step's end)."""

    def place(self) -> None:
        if self._k + 1 < self.n_sub:
            self._k += 1
            return
        super().place()


class _Hold(SumoPedestrians):
    """SUMO's walking speed of every walker the model drives set to 0 at first sight (``person.setSpeed``):
    SUMO's striping model then leaves it where moveToXY put it (cars see exactly the model's position)."""

    def plan(self, robot) -> None:
        super().plan(robot)
        import libsumo

        held = self.__dict__.setdefault("_held", set())
        for pid in self._plan[0]:
            if pid not in held:
                libsumo.person.setSpeed(pid, HOLD_SPEED)
                held.add(pid)


class _HoldOnce(_Hold, _Once):
    """:class:`_Hold` and :class:`_Once`: held walkers, placed once per control step."""


# name -> (SumoPedestrians class, SUMO pedestrian model)
VARIANTS = {
    "current": (SumoPedestrians, None),
    "noninteracting": (SumoPedestrians, "nonInteracting"),
    "tolerance": (_Tolerance, None),
    "once": (_Once, None),
    "hold": (_Hold, None),
    "hold_once": (_HoldOnce, None),
}


@contextlib.contextmanager
def variant(name: str):
    """The simulator builds this candidate's walker driver while inside."""
    cls, _ = VARIANTS[name]
    saved = simulator_module.SumoPedestrians
    simulator_module.SumoPedestrians = cls
    try:
        yield
    finally:
        simulator_module.SumoPedestrians = saved


def spec_of(scenario: str, name: str | None):
    """The scenario in the reactive world of candidate ``name`` (None: SUMO's striping world)."""
    spec = get_scenario(scenario)
    if name is None:
        return with_pedestrians(spec, "striping")
    model = VARIANTS[name][1]
    spec = with_pedestrians(spec, "reactive")
    return spec.with_options(pedestrian_model=model) if model else spec


def time_loop(scenario: str, seed: int, name: str | None, steps: int) -> float:
    """CPU ms per control step of apply + advance, robot driving straight ahead."""
    with variant(name or "current"):
        sim = SumoSimulator()
        sim.start(spec_of(scenario, name), seed)
        try:
            t0 = time.process_time()
            for _ in range(steps):
                sim.apply(Action(0.2, 0.0))
                sim.advance()
            return 1e3 * (time.process_time() - t0) / steps
        finally:
            sim.close()


def loop_costs(names, scenarios, seeds, steps, repeats) -> dict:
    worlds = [None, *names]
    time_loop(scenarios[0], seeds[0], "current", 5)  # warm-up: the crowd model's compiled kernels
    ms = {w: [] for w in worlds}
    n = 0
    for _ in range(repeats):
        for sc in scenarios:
            for seed in seeds:
                order = worlds[n % len(worlds):] + worlds[: n % len(worlds)]
                n += 1
                got = {w: time_loop(sc, seed, w, steps) for w in order}
                for w in worlds:
                    ms[w].append(got[w])
    base = np.array(ms[None])
    cur = np.array(ms["current"]) if "current" in ms else None
    out = {"striping_ms": float(np.median(base))}
    for w in names:
        a = np.array(ms[w])
        out[w] = {"ms": float(np.median(a)), "ratio": float(np.median(a / base))}
        if cur is not None:
            out[w]["vs_current"] = float(np.median(a / cur))
        print(f"loop {w:15s} {out[w]['ms']:.3f} ms/step, ratio to striping {out[w]['ratio']:.2f}", flush=True)
    return out


def episodes(name: str, scenarios, seeds, steps, iterations) -> dict:
    """episode id -> (tracks, summary) of every (scenario, seed, planner) in candidate ``name``'s world."""
    from sumo_crowd.episode.loop import run_episode

    out = {}
    with variant(name):
        for sc in scenarios:
            for seed in seeds:
                for planner in ("straight", "mcts-cv"):
                    opts = {"iterations": iterations} if planner != "straight" else {}
                    sim = SumoSimulator()
                    sim_spec = spec_of(sc, name)
                    res = run_episode(sim_spec, planner, seed, sim=sim, planner_options=opts, max_steps=steps)
                    out[f"{sc}-{planner}-s{seed}"] = (res.tracks, res.summary)
    return out


@functools.lru_cache(maxsize=None)
def _walkable(scenario: str):
    from sumo_crowd.worlds.sumo.demand import net_file_for
    from sumo_crowd.worlds.sumo.walk_paths import walk_geometry

    return walk_geometry(net_file_for(get_scenario(scenario))).walkable


def checks(runs: dict, dt: float) -> dict:
    """The reactive world's limits over a candidate's own tracks (see the module doc)."""
    fastest, outside, overlaps, contacts, ped_steps = 0.0, 0, 0, 0, 0
    for eid, (tr, _) in runs.items():
        walkable = _walkable(eid.split("-")[0])
        peds = tr[tr.kind == "pedestrian"]
        cars = tr[tr.kind == "vehicle"]
        by_step = {s: g for s, g in peds.groupby("step")}
        cars_by_step = {s: g for s, g in cars.groupby("step")}
        prev = None
        for s in sorted(by_step):
            g = by_step[s]
            cur = dict(zip(g.agent_id, g[["x", "y"]].to_numpy()))
            if prev is not None:
                both = [i for i in cur if i in prev]
                for i in both:
                    fastest = max(fastest, float(np.linalg.norm(cur[i] - prev[i])) / dt)
                    ped_steps += 1
                inside = [i for i in both if walkable.clearance_at(prev[i][None])[0] >= 0]
                if inside:
                    outside += int((walkable.clearance_at(np.array([cur[i] for i in inside])) < -1e-6).sum())
                for n, i in enumerate(both):
                    for j in both[n + 1:]:
                        before = 2 * BODY_RADIUS - np.linalg.norm(prev[i] - prev[j])
                        after = 2 * BODY_RADIUS - np.linalg.norm(cur[i] - cur[j])
                        overlaps += int(after > max(MAX_OVERLAP, before) + 1e-6)
            c = cars_by_step.get(s)
            if c is not None and len(c) and cur:
                veh = np.column_stack([c.x, c.y, c.heading, np.zeros(len(c)), c.length, c.width])[None]
                d = vehicle_distance(np.array(list(cur.values())), veh)
                contacts += int((d < PED_RADIUS).sum())
            prev = cur
    return {"max_step_speed": fastest, "ped_steps": ped_steps, "steps_out_of_walkable": outside,
            "new_overlaps_above_0.1": overlaps, "car_walker_contacts": contacts,
            "speed_ok": fastest <= MAX_STEP_SPEED + 1e-6}


def compare(ref: dict, runs: dict) -> dict:
    """Row-by-row difference of a candidate's tracks from ``current``'s."""
    identical, outcomes, dped, dcar, missing = True, [], 0.0, 0.0, 0
    for eid, (tr, summ) in runs.items():
        rtr, rsumm = ref[eid]
        if summ["outcome"] != rsumm["outcome"] or summ["steps"] != rsumm["steps"]:
            outcomes.append(f"{eid}: {rsumm['outcome']}/{rsumm['steps']} -> {summ['outcome']}/{summ['steps']}")
        a = rtr.set_index(["step", "agent_id"])[["x", "y", "kind"]]
        b = tr.set_index(["step", "agent_id"])[["x", "y", "kind"]]
        if not (len(a) == len(b) and a.index.equals(b.index) and np.array_equal(a[["x", "y"]].to_numpy(),
                                                                            b[["x", "y"]].to_numpy())):
            identical = False
        j = a.join(b.add_suffix("_b"), how="inner")
        missing += len(a) + len(b) - 2 * len(j)
        d = np.hypot(j.x - j.x_b, j.y - j.y_b)
        if len(j):
            ped = (j.kind == "pedestrian").to_numpy()
            car = (j.kind == "vehicle").to_numpy()
            dped = max(dped, float(d[ped].max()) if ped.any() else 0.0)
            dcar = max(dcar, float(d[car].max()) if car.any() else 0.0)
    return {"identical": identical, "max_walker_diff_m": dped, "max_car_diff_m": dcar,
            "rows_not_in_both": missing, "outcomes_changed": outcomes}


def call_costs(repeats: int = 200) -> dict:
    """us per call of libsumo's person placement calls (see the module doc)."""
    import libsumo

    ext = libsumo._libsumo
    sim = SumoSimulator()
    sim.start(spec_of("shared_space", "current"), 0)
    try:
        for _ in range(20):
            sim.apply(Action(0.2, 0.0))
            sim.advance()
        p = libsumo.person
        ids = p.getIDList()
        xy = {i: p.getPosition(i) for i in ids}
        lane = {i: (p.getLaneID(i), p.getLanePosition(i)) for i in ids}
        angle = -1073741824.0
        calls = {
            "moveToXY keepRoute 3, threshold 100 (shipped)": lambda i: ext.person_moveToXY(i, "", *xy[i], angle, 3, 100.0),
            "moveToXY keepRoute 3, threshold 5": lambda i: ext.person_moveToXY(i, "", *xy[i], angle, 3, 5.0),
            "moveToXY keepRoute 2, threshold 5": lambda i: ext.person_moveToXY(i, "", *xy[i], angle, 2, 5.0),
            "moveToXY keepRoute 3, edge given": lambda i: ext.person_moveToXY(i, lane[i][0].rsplit("_", 1)[0], *xy[i],
                                                                              angle, 3, 100.0),
            "moveTo lane, offset": lambda i: ext.person_moveTo(i, lane[i][0], lane[i][1], angle),
            "getPosition (a cheap call)": lambda i: ext.person_getPosition(i),
        }
        out = {"walkers": len(ids)}
        for label, fn in calls.items():
            t0 = time.process_time()
            for _ in range(repeats):
                for i in ids:
                    fn(i)
            us = 1e6 * (time.process_time() - t0) / repeats / max(len(ids), 1)
            t0 = time.process_time()
            libsumo.simulationStep()
            out[label] = {"us_per_call": us, "next_step_us": 1e6 * (time.process_time() - t0)}
            print(f"{label:48s} {us:6.2f} us/call, next SUMO step {out[label]['next_step_us']:.0f} us", flush=True)
        return out
    finally:
        sim.close()


def save_runs(runs: dict, path: str) -> None:
    """Tracks of every episode (one parquet table) and their outcomes (``path + '.json'``)."""
    import pandas as pd

    pd.concat([tr.assign(episode=eid) for eid, (tr, _) in runs.items()], ignore_index=True).to_parquet(path)
    keep = {eid: {"outcome": s["outcome"], "steps": int(s["steps"])} for eid, (_, s) in runs.items()}
    with open(path + ".json", "w") as fh:
        json.dump(keep, fh)


def load_runs(path: str) -> dict:
    """What :func:`save_runs` wrote, as ``episodes`` gives it."""
    import pandas as pd

    tracks = pd.read_parquet(path)
    with open(path + ".json") as fh:
        outcomes = json.load(fh)
    return {eid: (tracks[tracks.episode == eid].reset_index(drop=True), outcomes[eid]) for eid in outcomes}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--scenarios", default=",".join(scenario_names()))
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--iterations", type=int, default=30)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--no-trajectories", action="store_true")
    ap.add_argument("--calls", action="store_true", help="only the cost of one libsumo call per walker")
    ap.add_argument("--save", metavar="FILE", help="write current's tracks here (parquet; outcomes in FILE.json)")
    ap.add_argument("--against", metavar="FILE", help="compare current with tracks --save wrote")
    args = ap.parse_args()
    names = [v for v in args.variants.split(",") if v]
    if "current" not in names:
        names.insert(0, "current")
    scenarios = [s for s in args.scenarios.split(",") if s]
    seeds = [int(s) for s in args.seeds.split(",") if s]
    print(f"load average {os.getloadavg()}", flush=True)
    if args.calls:
        print("RESULT " + json.dumps({"calls": call_costs(), "load_average": os.getloadavg()}))
        return
    result = {"steps": args.steps, "seeds": seeds, "scenarios": scenarios,
              "loop": loop_costs(names, scenarios, seeds, args.steps, args.repeats)}
    print(f"load average {os.getloadavg()}", flush=True)
    if not args.no_trajectories:
        dt = get_scenario(scenarios[0]).control_dt
        ref = episodes("current", scenarios, seeds, args.steps, args.iterations)
        result["behaviour"] = {"current": checks(ref, dt)}
        print(f"behaviour current: {result['behaviour']['current']}", flush=True)
        if args.save:
            save_runs(ref, args.save)
        if args.against:
            result["behaviour"]["current_vs_before"] = compare(load_runs(args.against), ref)
            print(f"behaviour current against {args.against}: {result['behaviour']['current_vs_before']}", flush=True)
        for w in names:
            if w == "current":
                continue
            runs = episodes(w, scenarios, seeds, args.steps, args.iterations)
            result["behaviour"][w] = {**compare(ref, runs), **checks(runs, dt)}
            print(f"behaviour {w}: {result['behaviour'][w]}", flush=True)
    print(f"load average {os.getloadavg()}", flush=True)
    print("RESULT " + json.dumps(result))


if __name__ == "__main__":
    main()
