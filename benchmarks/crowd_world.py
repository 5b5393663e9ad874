"""The reactive SUMO world against the striping one on the same scenes: loop cost and the fastest
pedestrian step.

    python benchmarks/crowd_world.py [--scenarios shared_space,crosswalk,...] [--seeds 0,1] [--steps 150] [--parts]

For each scenario and seed, both worlds (``--pedestrians striping`` and ``reactive``) run the same
demand with the robot driving straight ahead (speeding up to its top speed), one after the other in
this process, in alternating order. Timed: ``apply`` + ``advance`` per control step (this process's
CPU time: SUMO runs in-process), after the start-up. Measured on every frame: each pedestrian's step
speed (position change over the control step, between consecutive frames it is in).

Keys: ``ratio`` = reactive / striping time per control step, the median over (scenario, seed) runs,
and per scenario; ``max_step_speed`` per world (m/s), over all runs, per scenario, and the share of
pedestrian steps above 2.5 m/s. A short reactive run first loads the crowd model's compiled
kernels (once per process; not timed). Final line: ``RESULT {json}``.

``--parts``: also where each world's control step goes (wall clock in the loop, us per control step,
median over the runs; each timer adds about a microsecond, so take ``ratio`` from a run without it):
``sumo_step`` (SUMO's own sub-steps), ``place`` (the reactive walkers' ``person.moveToXY`` calls),
``plan`` (reading the walkers, the crowd model's step), ``frame`` (reading every agent into the Frame,
with ``patch``: the model's walkers written into it), ``total``; and ``sumo_floor``: the reactive
world's ``sumo_step + place`` over the striping world's ``total``, per run, median: what SUMO alone
costs the reactive world, in units of the striping world's whole loop.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from collections import Counter

import numpy as np

from planner.types import PEDESTRIAN, Action
from sumo_crowd.crowd import MAX_STEP_SPEED
from sumo_crowd.worlds.sumo.scenarios import get_scenario, scenario_names
from sumo_crowd.worlds.sumo.simulator import SumoSimulator

PARTS = Counter()  # part -> seconds, while --parts times them


@contextlib.contextmanager
def timed_parts():
    """Time the loop's parts (see the module doc) into PARTS, by wrapping them for the duration."""
    import libsumo

    from sumo_crowd.worlds.sumo import pedestrians, simulator

    targets = [(libsumo, "simulationStep", "sumo_step"), (pedestrians.SumoPedestrians, "place", "place"),
               (pedestrians.SumoPedestrians, "plan", "plan"), (pedestrians.SumoPedestrians, "patch", "patch"),
               (simulator.SumoSimulator, "_frame", "frame")]
    saved = [(obj, name, obj.__dict__[name]) for obj, name, _ in targets]

    def timed(fn, part):
        def call(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                PARTS[part] += time.perf_counter() - t0
        return call

    for obj, name, part in targets:
        setattr(obj, name, timed(obj.__dict__[name], part))
    try:
        yield
    finally:
        for obj, name, fn in saved:
            setattr(obj, name, fn)


def run(scenario: str, seed: int, pedestrians: str, steps: int) -> dict:
    spec = get_scenario(scenario)
    sim = SumoSimulator(pedestrians=pedestrians)
    frame = sim.start(spec, seed)
    prev, speeds, cpu = {}, [], 0.0
    PARTS.clear()
    wall = time.perf_counter()
    try:
        for _ in range(steps):
            t0 = time.process_time()
            sim.apply(Action(0.2, 0.0))
            frame = sim.advance()
            cpu += time.process_time() - t0
            ped = frame.kind == PEDESTRIAN
            cur = dict(zip([i for i, k in zip(frame.ids, frame.kind) if k == PEDESTRIAN], frame.pos[ped]))
            speeds += [float(np.linalg.norm(p - prev[i])) / spec.control_dt for i, p in cur.items() if i in prev]
            prev = cur
    finally:
        sim.close()
    s = np.array(speeds) if speeds else np.zeros(1)
    parts = {k: 1e6 * v / steps for k, v in PARTS.items()}
    return {"ms_per_step": 1e3 * cpu / steps, "max_speed": float(s.max()), "over": int((s > MAX_STEP_SPEED + 1e-6).sum()),
            "ped_steps": len(speeds), "parts": parts}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default=",".join(scenario_names()))
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--parts", action="store_true", help="also time the loop's parts (see the module doc)")
    args = ap.parse_args()
    scenarios = [s for s in args.scenarios.split(",") if s]
    seeds = [int(s) for s in args.seeds.split(",") if s]
    run(scenarios[0], seeds[0], "reactive", 5)  # warm-up: the model's compiled kernels load once per process
    rows = []
    with timed_parts() if args.parts else contextlib.nullcontext():
        for n, (sc, seed) in enumerate((sc, seed) for sc in scenarios for seed in seeds):
            order = ("striping", "reactive") if n % 2 == 0 else ("reactive", "striping")
            rows.append(_pair(sc, seed, order, args.steps))
    result = _summary(rows, scenarios, seeds, args)
    print("RESULT " + json.dumps(result))


def _pair(sc: str, seed: int, order: tuple, steps: int) -> dict:
    """Both worlds on one scene, in ``order``: one row."""
    res = {w: run(sc, seed, w, steps) for w in order}
    r = {"scenario": sc, "seed": seed, **{f"{w}_{k}": v for w, x in res.items() for k, v in x.items()},
         "ratio": res["reactive"]["ms_per_step"] / res["striping"]["ms_per_step"]}
    print(f"{sc:16s} seed {seed}: striping {r['striping_ms_per_step']:.2f} ms/step (max {r['striping_max_speed']:.2f}"
          f" m/s), reactive {r['reactive_ms_per_step']:.2f} ms/step (max {r['reactive_max_speed']:.2f} m/s), "
          f"ratio {r['ratio']:.2f}", flush=True)
    return r


def _summary(rows: list[dict], scenarios: list[str], seeds: list[int], args) -> dict:
    result = {"steps": args.steps, "seeds": seeds, "ratio": float(np.median([r["ratio"] for r in rows]))}
    for w in ("striping", "reactive"):
        steps = sum(r[f"{w}_ped_steps"] for r in rows)
        result[w] = {"max_step_speed": max(r[f"{w}_max_speed"] for r in rows),
                     "share_over_2.5": sum(r[f"{w}_over"] for r in rows) / max(steps, 1), "ped_steps": steps}
    result["per_scenario"] = {
        sc: {"ratio": float(np.median([r["ratio"] for r in rows if r["scenario"] == sc])),
             "striping_max_speed": max(r["striping_max_speed"] for r in rows if r["scenario"] == sc),
             "reactive_max_speed": max(r["reactive_max_speed"] for r in rows if r["scenario"] == sc),
             "reactive_ms_per_step": float(np.median([r["reactive_ms_per_step"] for r in rows if r["scenario"] == sc])),
             "striping_ms_per_step": float(np.median([r["striping_ms_per_step"] for r in rows if r["scenario"] == sc]))}
        for sc in scenarios}
    if args.parts:
        for w in ("striping", "reactive"):
            names = sorted({k for r in rows for k in r[f"{w}_parts"]})
            parts = {k: float(np.median([r[f"{w}_parts"].get(k, 0.0) for r in rows])) for k in names}
            parts["total"] = float(np.median([1e3 * r[f"{w}_ms_per_step"] for r in rows]))
            result[f"{w}_parts_us"] = parts
        result["sumo_floor"] = float(np.median([
            (r["reactive_parts"].get("sumo_step", 0.0) + r["reactive_parts"].get("place", 0.0))
            / (1e3 * r["striping_ms_per_step"]) for r in rows]))
    return result


if __name__ == "__main__":
    main()
