"""Running (or continuing) a batch: the manifest, the choice of tasks still to do, and committing
each finished task to the results directory as it arrives from an executor."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pandas as pd

from sumo_crowd import __version__
from sumo_crowd.batch.config import BatchConfig, Task, count_tasks, episode_seeds, iter_tasks
from sumo_crowd.batch.layout import ResultsDir, make_row, read_manifest
from sumo_crowd.batch.lock import LOCK_FILE, BatchLock
from sumo_crowd.batch.tables import BatchResult, finalize, report_damaged
from sumo_crowd.errors import UserError
from sumo_crowd.batch.executors import make_executor, run_task
from sumo_crowd.fileio import (atomic_write_bytes, atomic_write_json, file_sha256, parquet_problem,
                               remove_leftover_tmp, writable_dir)

MODELS_DIRS = (
    Path(__file__).resolve().parent.parent.parent / "planner" / "predictors" / "models",  # response RNNs
    Path(__file__).resolve().parent.parent / "models",  # models of other simulators (highway-env)
)


def build_manifest(config: BatchConfig, runtime: dict, scenario_info: dict | None = None) -> dict:
    models = {}
    for models_dir in MODELS_DIRS:
        if models_dir.is_dir():
            for p in sorted(models_dir.iterdir()):
                if p.is_file() and p.suffix in (".pt", ".pth", ".json", ".npz"):
                    models[p.name] = file_sha256(p)
    versions = {"sumo_crowd": __version__, "python": sys.version.split()[0],
                "numpy": np.__version__, "pandas": pd.__version__}
    for mod in ("sumolib", "torch", "pyarrow"):
        try:
            versions[mod] = getattr(__import__(mod), "__version__", "unknown")
        except Exception:  # noqa: BLE001 - optional in the manifest
            pass
    return {"format": 1, "config": config.identity(), "runtime": runtime, "versions": versions,
            "model_checksums": models, "scenario_info": scenario_info or {},
            "seeds": episode_seeds(config.seed, config.episodes)}


def check_out_dir(res: ResultsDir, config: BatchConfig, resume: bool) -> dict | None:
    """Refuse to mix batches in one directory; return the existing manifest when resuming."""
    if not res.root.exists():
        return None
    if not res.manifest.exists():
        if any(p.name != LOCK_FILE and not p.name.endswith(".tmp") for p in res.root.iterdir()):
            raise UserError(f"{res.root} exists and is not a batch results directory; choose another --out")
        return None
    old = read_manifest(res)
    if old.get("config") != config.identity():
        diff = sorted(k for k in set(old.get("config", {})) | set(config.identity())
                      if old.get("config", {}).get(k) != config.identity().get(k))
        if resume and _grows(old.get("config", {}), config):
            return old  # the same batch with more seeds: the first ones are the same (episode_seeds)
        raise UserError(f"{res.root} holds a batch with another configuration (differs in: {', '.join(diff)}); "
                        "choose another --out (finished work is never overwritten)")
    if not resume:
        raise UserError(f"{res.root} already holds this batch; pass --resume to continue it, or choose another --out")
    return old


def _grows(old_config: dict, config: BatchConfig) -> bool:
    """Whether ``config`` is ``old_config`` grown: at least as many episodes per (scenario, planner) and
    the old planners and scenarios among its own, everything else the same. Resuming it runs only the new
    (scenario, planner, seed) episodes: the first n episode seeds are the same for any count, and the
    robot-absent run of a (scenario, seed) is shared by every planner."""
    new = config.identity()
    grown = {"episodes", "planners", "scenarios"}
    rest = {k for k in set(old_config) | set(new) if k not in grown}
    if not all(old_config.get(k) == new.get(k) for k in rest):
        return False
    old_n = old_config.get("episodes")
    if not isinstance(old_n, int) or isinstance(old_n, bool) or config.episodes < old_n:
        return False
    return all(set(old_config.get(k) or ()) <= set(new[k]) for k in ("planners", "scenarios"))


def run_batch(config: BatchConfig, specs: dict[str, Any], out: str | Path, *, workers: int = 1,
              executor: str = "local", scheduler: str | None = None, resume: bool = False,
              retry_errors: bool = False, episode_fn: Callable | None = None,
              paired_fn: Callable | None = None, backend: str | None = None,
              scenario_info: dict | None = None, progress: bool = True,
              task_timeout_s: float | None = None, max_tasks_per_worker: int | None = 50) -> BatchResult:
    """Run (or continue) a batch and rebuild ``episodes.parquet``.

    ``specs`` maps each scenario name to the object handed to the episode function.
    ``episode_fn(spec, planner, seed, *, with_robot, planner_options, backend)`` returns an object
    with ``summary`` (dict) and ``tracks`` (DataFrame); default ``sumo_crowd.episode.loop.run_episode``.
    ``paired_fn(robot_tracks, absent_tracks) -> dict`` gives the columns paired with the robot-absent run
    (default :func:`sumo_crowd.batch.tables.default_paired`: disturbance and the humans' extra path and time).
    """
    res = ResultsDir(out)
    writable_dir(res.root)  # a file, an unwritable place, a full disk: refused before any work
    with BatchLock(res.root):
        return _run_locked(res, config, specs, workers=workers, executor=executor, scheduler=scheduler,
                           resume=resume, retry_errors=retry_errors, episode_fn=episode_fn, paired_fn=paired_fn,
                           backend=backend, scenario_info=scenario_info, progress=progress,
                           task_timeout_s=task_timeout_s, max_tasks_per_worker=max_tasks_per_worker)


def _run_locked(res: ResultsDir, config: BatchConfig, specs, *, workers, executor, scheduler, resume,
                retry_errors, episode_fn, paired_fn, backend, scenario_info, progress, task_timeout_s,
                max_tasks_per_worker) -> BatchResult:
    old = check_out_dir(res, config, resume)
    missing = [s for s in config.scenarios if s not in specs]
    if missing:
        raise UserError(f"no scenario definition for: {', '.join(missing)}")
    ex = make_executor(executor, workers=workers, scheduler=scheduler, task_timeout_s=task_timeout_s,
                       max_tasks_per_worker=max_tasks_per_worker)
    ex.check()  # an unreachable scheduler is a one-line error before anything is written
    runtime = {"workers": workers, "executor": executor, "scheduler": scheduler,
               "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    manifest = build_manifest(config, runtime, scenario_info)
    if old:
        manifest["runs"] = old.get("runs", []) + [runtime]
        if old.get("model_checksums") and old["model_checksums"] != manifest["model_checksums"]:
            print(f"warning: model files changed since this batch started ({res.root})", file=sys.stderr)
    else:
        manifest["runs"] = [runtime]
    leftovers = remove_leftover_tmp(res.root, recursive=True, all_pids=True)  # we hold the lock: no writer
    if leftovers:
        shown = ", ".join(res.rel(p) for p in leftovers[:5]) + (f" and {len(leftovers) - 5} more" if len(leftovers) > 5 else "")
        print(f"note: removed {len(leftovers)} temporary file(s) left by an interrupted run: {shown}", file=sys.stderr)
    atomic_write_json(res.manifest, manifest)

    total = count_tasks(config)
    done = sum(1 for t in iter_tasks(config) if _is_done(res, t, retry_errors))
    report_damaged(res, "its episode runs again")
    if backend is None:
        from sumo_crowd.worlds.catalog import get_world

        backend = get_world(config.sim).default_backend
    jobs = ((t, run_task, (specs[t.scenario], t.planner, t.seed, not t.absent, config.planner_options,
                           backend, episode_fn)) for t in iter_tasks(config) if not _is_done(res, t, retry_errors))

    ran = 0
    bar = _progress_bar(total, done, progress)
    errors_now = 0
    try:
        for task, payload in ex.run(jobs):
            _commit(res, config, task, payload)
            ran += 1
            if not payload.get("ok"):
                errors_now += 1
            if bar is not None:
                bar.update(1)
                bar.set_postfix(errors=errors_now, refresh=False)
    finally:
        if bar is not None:
            bar.close()
    result = finalize(res, config, paired_fn=paired_fn, ran=ran, skipped=done)
    report_damaged(res, "left out of episodes.parquet; `sumo-crowd batch --resume` runs its episode again")
    return result


def _is_done(res: ResultsDir, task: Task, retry_errors: bool) -> bool:
    """Whether ``task`` has a whole result: a readable row (and, for a finished episode, a readable
    trajectory and decisions table when they were written). A damaged row, trajectory or decisions
    table is set aside as ``<name>.damaged`` and named in ``res.damaged``: its episode runs again."""
    row = res.read_row(task)
    path = res.row_path(task)
    if row is None:
        if path in res.damaged and path.exists():
            res.set_aside(path)
        return False
    if retry_errors and row.get("outcome") == "error":
        return False
    if row.get("outcome") == "error":
        return True
    for data in (res.trajectory_path(task), res.decisions_path(task)):
        problem = parquet_problem(data) if data.exists() else None
        if problem:
            res.damaged[data] = problem
            res.set_aside(data)
            res.set_aside(path)
            return False
    return True


def _progress_bar(total: int, initial: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc="episodes", unit="ep", file=sys.stderr,
                dynamic_ncols=True, smoothing=0.1)


def _commit(res: ResultsDir, config: BatchConfig, task: Task, payload: dict) -> None:
    """Write one finished task: trajectory and decisions (or traceback) first, then its row (the
    completion mark)."""
    if payload.get("ok") and payload.get("tracks") is not None:
        atomic_write_bytes(res.trajectory_path(task), payload["tracks"])
    if payload.get("ok") and payload.get("decisions") is not None:
        atomic_write_bytes(res.decisions_path(task), payload["decisions"])
    if not payload.get("ok") and payload.get("traceback"):
        atomic_write_bytes(res.error_path(task), payload["traceback"].encode())
    res.write_row(task, make_row(task, config, payload))
