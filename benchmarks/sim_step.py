"""Control steps per second: our loop (SUMO steps + Frame + robot control + observation) against raw
libsumo stepping of the same scenario, and libsumo against traci.

    python benchmarks/sim_step.py [--scenario mixed_traffic] [--peds 12] [--steps 250] [--warmup 10] [--repeats 5]
        [--pedestrians striping|reactive]

``--pedestrians reactive``: the loop parts (``loop``, ``traci``) run the crowd model's walkers
(``sumo_crowd/worlds/sumo/pedestrians.py``); the raw parts stay SUMO with its own walkers, so
``overhead_ratio`` then also counts the crowd model's step and its ``person.moveToXY`` calls.

All parts run in this one process, one after the other (libsumo holds one simulation at a time; it
is started anew for each part), on the same SUMO command line (same network, demand and seed), and
time ``--steps`` control steps of ``control_dt / sumo_step`` SUMO steps each, after the start-up
control step and ``--warmup`` more (not timed). Parts run once per round, in a rotated order, over
``--repeats`` rounds; each ratio is the median over rounds of the ratio within a round (load drift
between rounds cancels), each speed the median over rounds.

libsumo figures use this process's CPU time (``time.process_time``: SUMO runs in-process, and time
spent descheduled by other users of a shared machine is not counted); figures involving traci use
wall time (SUMO is then another process). ``overhead_ratio_wall`` gives the wall-time version.
Final line: ``RESULT {json}``.

Parts:

* ``loop``       SumoSimulator(libsumo): apply(action) + advance() + Observer.observe(), what an
                 episode does per control step (minus planning and recording);
* ``raw``        libsumo.simulationStep() only: no robot, no subscriptions (the issue's reference);
* ``raw_robot``  simulationStep() + the robot driven by moveToXY each SUMO step (RobotController,
                 the same actions), no subscriptions, no Frame, no observation: SUMO's own cost of
                 hosting the robot, which no loop can avoid;
* ``traci``      the loop over the traci backend;
* ``traci_raw``  traci simulationStep() only.

Keys: ``overhead_ratio`` = loop / raw (time per control step), ``libsumo_vs_traci`` = traci loop /
libsumo loop (what a user of the simulator sees), ``libsumo_vs_traci_raw`` = traci raw / libsumo
raw (the transport alone), ``overhead_vs_raw_robot`` = loop / raw_robot (the Python side alone).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

from sumo_crowd.worlds.sumo.scenario_schema import PEDESTRIAN_CHOICES

PARTS = ("raw", "raw_robot", "loop", "traci_raw", "traci")


def _spec(args):
    from sumo_crowd.worlds.sumo.scenarios import get_scenario

    spec = get_scenario(args.scenario).with_options(ped_count=(args.peds, args.peds), ped_depart_window_s=(0.0, 2.0))
    if args.pedestrians:
        spec = spec.with_options(pedestrians=args.pedestrians)
    horizon = (args.steps + args.warmup + 1) * spec.control_dt + 5
    return spec.with_options(time_limit_s=max(spec.time_limit_s, horizon))


def _actions(n):
    from planner.types import ActionSet

    aset = ActionSet()
    return [aset.action((7 * k) % len(aset)) for k in range(n)]  # a fixed, varied action sequence


def part_loop(args, backend: str) -> dict:
    from sumo_crowd.episode.observe import Observer
    from sumo_crowd.worlds.sumo import make_simulator

    spec = _spec(args)
    sim = make_simulator(backend)
    observer = Observer(spec.sensing_radius)
    frame = sim.start(spec, args.seed)  # includes the start-up control step
    observer.observe(frame, sim.goal, sim.robot_spec)
    acts = _actions(args.warmup + args.steps)
    for a in acts[: args.warmup]:
        sim.apply(a)
        observer.observe(sim.advance(), sim.goal, sim.robot_spec)
    agents = 0
    t0, c0 = time.perf_counter(), time.process_time()
    for a in acts[args.warmup :]:
        sim.apply(a)
        frame = sim.advance()
        observer.observe(frame, sim.goal, sim.robot_spec)
        agents += len(frame.ids)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    sim.close()
    return {"wall": wall / args.steps, "cpu": cpu / args.steps, "mean_agents": agents / args.steps}


def part_raw(args, backend: str, robot: bool) -> dict:
    import tempfile
    from pathlib import Path

    from sumo_crowd.worlds.sumo.demand import net_file_for, net_for, write_demand
    from sumo_crowd.worlds.sumo.robot import RobotController
    from sumo_crowd.worlds.sumo.simulator import SumoSimulator

    spec = _spec(args)
    with tempfile.TemporaryDirectory() as d:
        demand = write_demand(spec, args.seed, Path(d))
        runner = SumoSimulator(backend, keep_files=True)  # the folder is the TemporaryDirectory's
        runner.run_dir = Path(d)
        cmd = runner.sumo_command(spec, net_file_for(spec), demand)
        if backend == "libsumo":
            import libsumo as s

            s.start(cmd)
        else:
            runner._launch(cmd)  # a SUMO subprocess with its own port, as the traci backend starts it
            s = runner.sim
        ctrl = None
        if robot:
            ctrl = RobotController(s, spec, net_for(spec), "planner")
            ctrl.insert()
        n_sub = spec.steps_per_control
        step = s.simulationStep
        acts = _actions(args.warmup + args.steps)

        def control_step(a):
            if ctrl is None:
                for _ in range(n_sub):
                    step()
            else:
                ctrl.apply(a)
                for _ in range(n_sub):
                    ctrl.before_substep()
                    step()

        for _ in range(n_sub):  # as the loop's start-up control step (robot held at its start)
            ctrl.before_substep() if ctrl else None
            step()
        for a in acts[: args.warmup]:
            control_step(a)
        t0, c0 = time.perf_counter(), time.process_time()
        for a in acts[args.warmup :]:
            control_step(a)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        agents = s.person.getIDCount() + s.vehicle.getIDCount() - (1 if robot else 0)
        if backend == "libsumo":
            s.close()
        else:
            runner.close()
    return {"wall": wall / args.steps, "cpu": cpu / args.steps, "agents_at_end": agents}


def run_part(part: str, args) -> dict:
    if part == "loop":
        return part_loop(args, "libsumo")
    if part == "traci":
        return part_loop(args, "traci")
    backend = "traci" if part == "traci_raw" else "libsumo"
    return part_raw(args, backend, robot=part == "raw_robot")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="mixed_traffic")
    ap.add_argument("--peds", type=int, default=12)
    ap.add_argument("--steps", type=int, default=250)
    ap.add_argument("--warmup", type=int, default=10, help="control steps run before timing (not timed)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--pedestrians", choices=PEDESTRIAN_CHOICES, default=None,
                    help="who moves the walkers in the loop parts (default: the scenario's); the raw parts are SUMO alone")
    args = ap.parse_args()
    from tqdm import tqdm

    wall: dict[str, list[float]] = {p: [] for p in PARTS}
    cpu: dict[str, list[float]] = {p: [] for p in PARTS}
    info = {}
    load0 = os.getloadavg()[0]
    for k in tqdm(range(args.repeats), desc="sim_step rounds", file=sys.stderr):
        for part in PARTS[k % len(PARTS) :] + PARTS[: k % len(PARTS)]:  # rotated: no part always first
            r = run_part(part, args)
            wall[part].append(r["wall"])
            cpu[part].append(r["cpu"])
            info[part] = r
    load1 = os.getloadavg()[0]

    def ratio(times, a, b):  # median over rounds of the within-round ratio
        return statistics.median(x / y for x, y in zip(times[a], times[b]))

    med = {k: statistics.median(v) for k, v in wall.items()}
    cmed = {k: statistics.median(v) for k, v in cpu.items()}
    result = {
        "scenario": args.scenario,
        "pedestrians": _spec(args).pedestrians,
        "peds": args.peds,
        "control_steps": args.steps,
        "warmup_steps": args.warmup,
        "sumo_steps_per_control": _spec(args).steps_per_control,
        "repeats": args.repeats,
        "mean_agents": round(info["loop"]["mean_agents"], 2),
        "loop_steps_per_s": round(1.0 / cmed["loop"], 1),
        "raw_steps_per_s": round(1.0 / cmed["raw"], 1),
        "raw_robot_steps_per_s": round(1.0 / cmed["raw_robot"], 1),
        "loop_wall_steps_per_s": round(1.0 / med["loop"], 1),
        "raw_wall_steps_per_s": round(1.0 / med["raw"], 1),
        "traci_steps_per_s": round(1.0 / med["traci"], 1),
        "traci_raw_steps_per_s": round(1.0 / med["traci_raw"], 1),
        "loop_us_per_step": round(1e6 * cmed["loop"], 1),
        "raw_us_per_step": round(1e6 * cmed["raw"], 1),
        "raw_robot_us_per_step": round(1e6 * cmed["raw_robot"], 1),
        "overhead_ratio": round(ratio(cpu, "loop", "raw"), 3),
        "overhead_ratio_wall": round(ratio(wall, "loop", "raw"), 3),
        "overhead_vs_raw_robot": round(ratio(cpu, "loop", "raw_robot"), 3),
        "libsumo_vs_traci": round(ratio(wall, "traci", "loop"), 2),
        "libsumo_vs_traci_raw": round(ratio(wall, "traci_raw", "raw"), 2),
        "load_avg_1min": [round(load0, 2), round(load1, 2)],
    }
    for k, v in result.items():
        print(f"{k:>24}: {v}")
    print("RESULT " + json.dumps(result))


if __name__ == "__main__":
    main()
