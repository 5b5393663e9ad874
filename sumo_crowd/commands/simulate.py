"""`sumo-crowd simulate`: run one episode, write its trajectory and summary, print a one-line result."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

from planner.predictors.precision import PRECISIONS
from planner.registry import PRESETS
from sumo_crowd.commands.argtypes import add_pedestrians_argument, add_sef2_weight_argument, float_in, int_in, sef2_weight_options
from sumo_crowd.errors import UserError
from sumo_crowd.limits import BUDGET_MS_MAX, ITERATIONS_MAX, SEED_MAX, TIME_LIMIT_S_MAX
from sumo_crowd.worlds.sumo import SUMO_BACKENDS as BACKENDS  # the one list

PRESET_NAMES = tuple(PRESETS)
seed_type = int_in(0, SEED_MAX, "--seed")
budget_ms_type = float_in(0, BUDGET_MS_MAX, "--budget-ms", unit="ms")
iterations_type = int_in(1, ITERATIONS_MAX, "--iterations")
time_limit_type = float_in(0, TIME_LIMIT_S_MAX, "--time-limit", unit="s")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate",
        help="run one episode and write trajectory.parquet + summary.json",
        description="Run one episode of a scenario with a planner; writes DIR/trajectory.parquet and DIR/summary.json.",
    )
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--scenario", metavar="NAME", help="a bundled scenario (see `sumo-crowd scenarios`)")
    which.add_argument("--scenario-file", metavar="TOML", help="a user scenario (ScenarioSpec fields in TOML)")
    p.add_argument("--planner", default="straight", metavar="NAME", help="planner name (default: straight)")
    p.add_argument("--seed", type=seed_type, default=0, help=f"episode seed in [0, {SEED_MAX}] (default 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--force", action="store_true",
                   help="overwrite the episode already in --out (without it, an --out holding a summary.json is refused)")
    p.add_argument("--gui", action="store_true", help="show the run in sumo-gui (traci backend)")
    p.add_argument("--backend", choices=BACKENDS, default="libsumo", help="SUMO backend (default libsumo)")
    p.add_argument("--sim", metavar="WORLD",
                   help="the world: sumo, highway, ... (default: the world that holds --scenario)")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--budget-ms", type=budget_ms_type, metavar="B",
                        help=f"planning time budget per decision (ms, at most {BUDGET_MS_MAX:g})")
    budget.add_argument("--iterations", type=iterations_type, metavar="I",
                        help=f"search iterations per decision (at most {ITERATIONS_MAX}; the search tree is capped at "
                             "max_nodes, 60000 by default, and a decision's search stops when it is full)")
    p.add_argument("--time-limit", type=time_limit_type, metavar="S",
                   help=f"episode time limit in seconds (overrides the scenario's; at most {TIME_LIMIT_S_MAX:g})")
    p.add_argument("--checkpoint", metavar="CKPT",
                   help="response-RNN checkpoint (CKPT, CKPT.pt or CKPT.json from `sumo-crowd train`) for mcts-rnn* "
                        "(default: the scenario's model with --sim highway, else the shipped one)")
    p.add_argument("--sarl-checkpoint", metavar="CKPT",
                   help="SARL value network (a `sumo-crowd train-sarl` pair) for a sarl* planner instead of its shipped one")
    p.add_argument("--precision", choices=PRECISIONS, default=None,
                   help="number format of the mcts-rnn* predictor's decoder step (default auto: bfloat16 where "
                        "the CPU has native bfloat16 products, else float32)")
    p.add_argument("--preset", choices=PRESET_NAMES, default=None,
                   help="the MCTS planners' configuration: default (this project's safe planner) or paper "
                        "(Eiffert et al. 2020 exactly: its action set, plain UCT, no braking test or safety filter)")
    add_sef2_weight_argument(p)
    add_pedestrians_argument(p)
    p.add_argument("--no-robot", action="store_true", help="run the same seed without the robot (baseline)")
    p.add_argument("--no-map", action="store_true",
                   help="the planner ignores the drivable map (the paper's cost; offroad_share is still measured)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def resolve_scenario(args):
    """(spec, simulator or None) for the arguments; bad names raise UserError listing valid ones.
    None: the SUMO world, whose simulator ``run_episode`` builds from ``--backend`` / ``--gui``."""
    from sumo_crowd.worlds.sumo.scenarios import with_pedestrians
    from sumo_crowd.worlds.catalog import find_world, get_world

    if args.scenario_file:
        if args.sim not in (None, "sumo"):
            raise UserError(f"--scenario-file is a SUMO scenario; it cannot be used with --sim {args.sim}")
        from sumo_crowd.worlds.sumo.scenarios import load_scenario_toml

        spec, world = load_scenario_toml(args.scenario_file), get_world("sumo")
    else:
        world = find_world(args.scenario, args.sim)
        spec = world.make_scenario(args.scenario)
    sim = None if world.name == "sumo" else world.make_simulator(gui=args.gui)
    if args.time_limit is not None:
        spec = dataclasses.replace(spec, time_limit_s=float(args.time_limit))
    return with_pedestrians(spec, args.pedestrians), sim


def planner_options(args) -> dict:
    options = {}
    ckpt = args.checkpoint
    if ckpt is not None:
        from sumo_crowd.planners import checkpoint_sha256, load_checkpoint_predictor

        load_checkpoint_predictor(ckpt)  # refuse a missing / corrupt checkpoint before any simulation
        options["checkpoint"] = str(Path(ckpt).resolve())
        options["checkpoint_sha256"] = checkpoint_sha256(ckpt)
    if args.budget_ms is not None:
        options["budget_ms"] = args.budget_ms  # finite, in range: budget_ms_type
    if args.iterations is not None:
        options["iterations"] = args.iterations
    if args.sarl_checkpoint is not None:
        from sumo_crowd.planners import sarl_checkpoint_options

        options.update(sarl_checkpoint_options(args.sarl_checkpoint))
    if args.no_map:
        options["use_map"] = False
    if args.precision is not None:
        options["precision"] = args.precision
    if args.preset not in (None, "default"):
        options["preset"] = args.preset
    options.update(sef2_weight_options(args.sef2_accel_weight))
    return options


def format_result(summary: dict, out: Path) -> str:
    s = summary
    parts = [f"{s['scenario']} / {s['planner']} / seed {s['seed']}: {s['outcome']}"]
    parts.append(f"{s['steps']} steps")
    if s["outcome"] == "success":
        parts.append(f"time to goal {s['time_to_goal_s']:.1f} s")
    parts.append(f"path {s['path_length_m']:.1f} m")
    if math.isfinite(s["min_distance_m"]):
        parts.append(f"min distance {s['min_distance_m']:.2f} m")
    if math.isfinite(s.get("offroad_share", math.nan)):
        parts.append(f"off-road {100 * s['offroad_share']:.0f}% of steps")
    if s["message"]:
        parts.append(s["message"])
    return ", ".join(parts) + f" -> {out}"


def prepare_out(out: Path, force: bool) -> None:
    """Check ``--out`` (a writable directory: :func:`sumo_crowd.fileio.output_dir`) before any work: not
    holding a finished episode unless ``force``; an incomplete episode (files without summary.json: an
    interrupted run) and leftover temporary files are removed, each named."""
    from sumo_crowd.episode.loop import DECISIONS_FILE, SUMMARY_FILE, TRAJECTORY_FILE
    from sumo_crowd.fileio import remove_leftover_tmp

    if (out / SUMMARY_FILE).exists() and not force:
        raise UserError(f"--out {out} already holds an episode ({SUMMARY_FILE}); pass --force to overwrite it, "
                        "or choose another --out")
    if not (out / SUMMARY_FILE).exists():
        partial = [n for n in (TRAJECTORY_FILE, DECISIONS_FILE) if (out / n).exists()]
        if partial:
            print(f"note: {out} held an incomplete episode ({', '.join(partial)} without {SUMMARY_FILE}, left by an "
                  "interrupted run); it will be replaced", file=sys.stderr)
    for p in remove_leftover_tmp(out):
        print(f"note: removed {p}, a temporary file left by an interrupted run", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    from sumo_crowd.fileio import output_dir
    from sumo_crowd.planners import check_planner_name

    check_planner_name(args.planner)
    out = Path(args.out)
    with output_dir(out):
        prepare_out(out, args.force)
        return _run(args, out)


def _run(args: argparse.Namespace, out: Path) -> int:
    from sumo_crowd.episode.loop import run_episode, write_episode

    options = planner_options(args)
    spec, sim = resolve_scenario(args)
    result = run_episode(spec, args.planner, args.seed, out_dir=None, backend=args.backend, sim=sim,
                         planner_options=options, with_robot=not args.no_robot, gui=args.gui, progress=not args.quiet)
    try:
        write_episode(out, result)
    except OSError as exc:
        raise UserError(f"could not write the episode to {out} ({exc.strerror or exc}); nothing of it was written "
                        f"(outcome was {result.summary['outcome']})") from None
    print(format_result(result.summary, out))
    return 1 if result.summary["outcome"] == "error" else 0
