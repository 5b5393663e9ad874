"""``sumo-crowd batch``: run scenarios x planners x seeds into a results directory."""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

from planner.predictors.precision import PRECISIONS
from sumo_crowd.commands.argtypes import add_pedestrians_argument, add_sef2_weight_argument, float_in, int_in, sef2_weight_options
from sumo_crowd.commands.simulate import PRESET_NAMES, budget_ms_type, iterations_type, seed_type
from sumo_crowd.errors import UserError
from sumo_crowd.limits import EPISODE_TIMEOUT_S_MAX, EPISODES_MAX, WORKERS_MAX


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "batch", help="run scenarios x planners x seeds (local processes or Dask) into a results directory",
        description="Run every planner on the same seeds of every scenario, plus one robot-absent run per "
        "(scenario, seed). Each finished episode is saved at once; --resume continues an interrupted batch.",
    )
    add_batch_arguments(p)
    p.set_defaults(func=main)


def add_batch_arguments(p: argparse.ArgumentParser, *, require_out: bool = True) -> None:
    p.add_argument("--scenarios", help="comma-separated scenario names (default: all bundled scenarios)")
    p.add_argument("--planners", help="comma-separated planner names (default: all planners)")
    p.add_argument("--episodes", type=int_in(1, EPISODES_MAX, "--episodes"),
                   help=f"episodes (seeds) per scenario, at most {EPISODES_MAX} (default 10)")
    p.add_argument("--seed", type=seed_type, help="master seed in [0, 2147483647]; episode seeds derive from it (default 0)")
    p.add_argument("--workers", type=int_in(1, WORKERS_MAX, "--workers"), default=min(os.cpu_count() or 1, WORKERS_MAX),
                   help="parallel episodes (default: cores)")
    p.add_argument("--out", required=require_out, help="results directory")
    p.add_argument("--executor", choices=("local", "dask"), default="local",
                   help="local worker processes (default) or Dask distributed")
    p.add_argument("--scheduler", help="Dask scheduler address tcp://host:port (default: a LocalCluster on 127.0.0.1)")
    p.add_argument("--resume", action="store_true", help="continue the batch in --out (finished episodes are kept); with a larger --episodes "
                   "or more --planners / --scenarios, grow it (the first seeds are the same for any count)")
    p.add_argument("--retry-errors", action="store_true", help="with --resume: run erred episodes again")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--budget-ms", type=budget_ms_type, help="planning time budget per decision (ms, at most 60000)")
    budget.add_argument("--iterations", type=iterations_type,
                        help="search iterations per decision (deterministic budget; at most 1000000, the search tree "
                             "capped at max_nodes, 60000 by default)")
    p.add_argument("--scenario-file", help="a user scenario (.toml) to run as well")
    p.add_argument("--sim", metavar="WORLD", help="the world: sumo, highway, ... (default: the scenarios' world, else sumo)")
    p.add_argument("--episode-timeout-s", type=float_in(0, EPISODE_TIMEOUT_S_MAX, "--episode-timeout-s", unit="s"),
                   help="kill and mark as error an episode running longer than this many seconds of wall clock "
                        "(> 0; leave it out for no timeout)")
    p.add_argument("--checkpoint", metavar="CKPT",
                   help="response-RNN checkpoint for the mcts-rnn* planners (path + SHA-256 go into the manifest; "
                        "default: each highway scenario's own model with --sim highway, else the shipped one)")
    p.add_argument("--sarl-checkpoint", metavar="CKPT",
                   help="SARL value network (a `sumo-crowd train-sarl` pair) for the sarl* planners instead of their "
                        "shipped one (path + SHA-256 go into the manifest)")
    p.add_argument("--precision", choices=PRECISIONS, default=None,
                   help="number format of the mcts-rnn* predictor's decoder step (default auto; kept on --resume)")
    p.add_argument("--preset", choices=PRESET_NAMES, default=None,
                   help="the MCTS planners' configuration: default or paper (Eiffert et al. 2020 exactly); kept on --resume")
    p.add_argument("--no-map", action="store_true",
                   help="the planners ignore the drivable map (the paper's cost; offroad_share is still measured); "
                        "kept on --resume")
    add_sef2_weight_argument(p, "; stored in the manifest's planner_options; kept on --resume")
    add_pedestrians_argument(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _split(text: str | None) -> list[str] | None:
    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise UserError("empty name list")
    return names


def resolve_scenarios(names: list[str] | None, sim: str, scenario_file: str | None) -> tuple[list[str], dict, dict]:
    """(names, specs by name, scenario_info for the manifest); UserError lists valid names."""
    from sumo_crowd.worlds.catalog import get_world

    specs: dict = {}
    info: dict = {}
    world = get_world(sim)
    valid = world.scenario_names()
    file_spec = None
    if scenario_file:
        if sim != "sumo":
            raise UserError(f"--scenario-file is a SUMO scenario; it cannot be used with --sim {sim}")
        from sumo_crowd.worlds.sumo.scenarios import load_scenario_toml

        file_spec = load_scenario_toml(scenario_file)
    if names is None:
        names = [file_spec.name] if file_spec is not None else valid
    elif file_spec is not None and file_spec.name not in names:
        names = names + [file_spec.name]
    bad = [n for n in names if n not in valid and not (file_spec is not None and n == file_spec.name)]
    if bad:
        raise UserError(f"unknown scenario{'s' if len(bad) > 1 else ''} {', '.join(bad)}; "
                        f"valid scenarios{f' (--sim {sim})' if sim != 'sumo' else ''}: {', '.join(valid)}")
    for n in names:
        specs[n] = file_spec if file_spec is not None and n == file_spec.name else world.make_scenario(n)
        info[n] = _scenario_info(specs[n], sim)
    return names, specs, info


def infer_sim(names: list[str] | None) -> str:
    """The world of the named scenarios (all must share one), else ``sumo``."""
    from sumo_crowd.worlds.catalog import find_world

    if not names:
        return "sumo"
    worlds = {find_world(n).name for n in names}
    if len(worlds) > 1:
        raise UserError(f"the scenarios {', '.join(names)} belong to different worlds ({', '.join(sorted(worlds))}); "
                        "run one batch per world")
    return worlds.pop()


def _scenario_info(spec, sim: str) -> dict:
    info = {"sim": sim, "description": spec.description}
    if sim != "sumo":
        return info
    network = spec.network  # a SUMO ScenarioSpec: its network and the robot's goal
    if network:
        info["network"] = str(network)
        try:
            if Path(network).is_dir():
                from sumo_crowd.worlds.sumo.build import build_network

                info["net_file"] = str(build_network(network))
            else:
                info["net_file"] = str(Path(network).resolve())
        except UserError:
            raise
        except Exception as exc:  # noqa: BLE001 - the report can still draw paths without it
            print(f"warning: could not build the network of {spec.name}: {exc}", file=sys.stderr)
    info["goal"] = list(spec.goal)
    return info


def resolve_planners(names: list[str] | None, sim: str = "sumo") -> list[str]:
    """The named planners (UserError on unknown ones); none named: every planner the world ``sim`` can
    execute (a world without holonomic actions leaves out the holonomic planners)."""
    from sumo_crowd.planners import planner_action_kind, planner_names
    from sumo_crowd.worlds.catalog import get_world

    valid = list(planner_names())
    if names is None:
        kinds = get_world(sim).action_kinds
        return [n for n in valid if planner_action_kind(n) in kinds]
    bad = [n for n in names if n not in valid]
    if bad:
        raise UserError(f"unknown planner{'s' if len(bad) > 1 else ''} {', '.join(bad)}; valid planners: {', '.join(valid)}")
    return names


def _check_scheduler(address: str | None, executor: str) -> None:
    if address is None:
        return
    if executor != "dask":
        raise UserError("--scheduler needs --executor dask")
    if not re.match(r"^(tcp|tls|inproc|ws|wss)://[^\s/]+(:\d+)?/?$", address):
        raise UserError(f"--scheduler {address!r} is not an address like tcp://127.0.0.1:8786")


def config_from_args(args):
    """(BatchConfig, specs, scenario_info) from parsed arguments; with --resume, missing options
    are taken from the results directory's manifest."""
    from sumo_crowd.batch import BatchConfig, load_config

    old = None
    if args.resume and (Path(args.out) / "manifest.json").exists():
        old = load_config(args.out)
    scen_names = _split(args.scenarios)
    sim = args.sim or (old.sim if old else infer_sim(scen_names))
    scenario_file = str(Path(args.scenario_file).resolve()) if args.scenario_file else None
    if old is not None and scen_names is None and scenario_file is None:
        scen_names, scenario_file = list(old.scenarios), old.scenario_file
    names, specs, info = resolve_scenarios(scen_names, sim, scenario_file)
    pedestrians = args.pedestrians or (old.pedestrians if old is not None else None)
    if pedestrians is not None:
        from sumo_crowd.worlds.sumo.scenarios import with_pedestrians

        specs = {n: with_pedestrians(s, pedestrians) for n, s in specs.items()}
    planners = resolve_planners(_split(args.planners) or (list(old.planners) if old else None), sim)
    options = {}
    if args.budget_ms is not None:
        options["budget_ms"] = float(args.budget_ms)  # finite, in range: budget_ms_type
    elif args.iterations is not None:
        options["iterations"] = int(args.iterations)
    elif old is not None:
        options = {k: v for k, v in old.planner_options.items()
                   if k not in ("checkpoint", "checkpoint_sha256", "sarl_checkpoint", "sarl_checkpoint_sha256")}
    ckpt = args.checkpoint
    if ckpt is not None:
        from sumo_crowd.planners import checkpoint_sha256, load_checkpoint_predictor

        load_checkpoint_predictor(ckpt)  # refuse a missing / corrupt checkpoint before any episode
        options["checkpoint"] = str(Path(ckpt).resolve())
        options["checkpoint_sha256"] = checkpoint_sha256(ckpt)
    elif old is not None and "checkpoint" in old.planner_options:
        options["checkpoint"] = old.planner_options["checkpoint"]
        options["checkpoint_sha256"] = old.planner_options.get("checkpoint_sha256")
    if args.precision is not None:
        options["precision"] = args.precision
    elif old is not None and "precision" in old.planner_options:
        options["precision"] = old.planner_options["precision"]
    if args.preset is not None:
        options.pop("preset", None)
        if args.preset != "default":
            options["preset"] = args.preset
    elif old is not None and "preset" in old.planner_options:
        options["preset"] = old.planner_options["preset"]
    if args.no_map or (old is not None and old.planner_options.get("use_map") is False):
        options["use_map"] = False
    if args.sef2_accel_weight is not None:
        options.pop("sef2_accel_weight", None)
        options.update(sef2_weight_options(args.sef2_accel_weight))
    elif old is not None and "sef2_accel_weight" in old.planner_options:
        options["sef2_accel_weight"] = old.planner_options["sef2_accel_weight"]
    if "checkpoint" not in options:
        _note_default_checkpoints(specs, info, planners)
    _note_crowd_params(specs, info)
    if args.sarl_checkpoint is not None:
        from sumo_crowd.planners import sarl_checkpoint_options

        options.update(sarl_checkpoint_options(args.sarl_checkpoint))  # refuses a bad pair before any episode
    elif old is not None and "sarl_checkpoint" in old.planner_options:
        options["sarl_checkpoint"] = old.planner_options["sarl_checkpoint"]
        options["sarl_checkpoint_sha256"] = old.planner_options.get("sarl_checkpoint_sha256")
    sha = None
    if scenario_file:
        from sumo_crowd.fileio import file_sha256

        sha = file_sha256(Path(scenario_file))
    cfg = BatchConfig(
        scenarios=tuple(names), planners=tuple(planners),
        episodes=args.episodes if args.episodes is not None else (old.episodes if old else 10),
        seed=args.seed if args.seed is not None else (old.seed if old else 0),
        sim=sim, planner_options=options, scenario_file=scenario_file, scenario_file_sha256=sha,
        pedestrians=pedestrians,
    )
    return cfg, specs, info


def _note_default_checkpoints(specs: dict, info: dict, planners) -> None:
    """Record each scenario's own default mcts-rnn checkpoint (path + SHA-256) in its scenario_info."""
    from sumo_crowd.planners import checkpoint_sha256, uses_checkpoint

    if not any(uses_checkpoint(p) for p in planners):
        return
    for name, spec in specs.items():
        default = spec.default_checkpoint
        if default and name in info:
            info[name]["default_checkpoint"] = str(default)
            info[name]["default_checkpoint_sha256"] = checkpoint_sha256(default)


def _note_crowd_params(specs: dict, info: dict) -> None:
    """Record the crowd model's parameter file (path + SHA-256) in the scenario_info of every scenario
    whose walkers are ``reactive``: a batch names the calibration its people moved by."""
    from sumo_crowd.crowd.social_force import PARAMS_FILE
    from sumo_crowd.fileio import file_sha256
    from sumo_crowd.worlds.sumo.scenarios import ScenarioSpec

    for name, spec in specs.items():
        if isinstance(spec, ScenarioSpec) and spec.pedestrians == "reactive" and name in info and PARAMS_FILE.is_file():
            info[name]["crowd_params"] = str(PARAMS_FILE)
            info[name]["crowd_params_sha256"] = file_sha256(PARAMS_FILE)


def main(args) -> int:
    from sumo_crowd.batch.lock import BatchLock
    from sumo_crowd.fileio import output_dir

    _check_scheduler(args.scheduler, args.executor)
    if args.retry_errors and not args.resume:
        raise UserError("--retry-errors needs --resume")
    if args.resume and not (Path(args.out) / "manifest.json").exists():  # not a fresh default batch by mistake
        raise UserError(f"--resume: {args.out} holds no batch to continue (no manifest.json); leave out --resume "
                        "to start one there")
    # --out is checked before any work (building networks, loading checkpoints), and a second batch on
    # it is refused here, naming this one
    with output_dir(args.out), BatchLock(args.out):
        return _run(args)


def _run(args) -> int:
    from sumo_crowd.batch import format_summary, run_batch

    cfg, specs, info = config_from_args(args)
    try:
        result = run_batch(cfg, specs, args.out, workers=args.workers, executor=args.executor,
                           scheduler=args.scheduler, resume=args.resume, retry_errors=args.retry_errors,
                           scenario_info=info, progress=not args.no_progress,
                           task_timeout_s=args.episode_timeout_s)
    except KeyboardInterrupt:
        print(f"interrupted: finished episodes are kept in {args.out}; continue with "
              f"`sumo-crowd batch --out {args.out} --resume`", file=sys.stderr)
        raise
    print(format_summary(result), file=sys.stderr)
    print(f"results: {Path(args.out) / 'episodes.parquet'}  (report: sumo-crowd report {args.out})")
    return 1 if result.total and result.n_errors == result.total else 0
