"""Batches of episodes: scenarios x planners x seeds, run by local worker processes or Dask.

Episode ``e`` of every scenario uses seed ``episode_seeds(seed, n)[e]`` for every planner, so the
planners face the same crowds; each (scenario, seed) also gets one run with the robot absent, shared by
all planners, for the "disturbance with the robot absent" columns.

Results directory::

    manifest.json                                   exact configuration, versions, model checksums
    rows/<scenario>/<planner>/seed-<n>.json         one finished episode (written atomically, last)
    rows/<scenario>/_absent/seed-<n>.json           the robot-absent run of that seed
    trajectories/<scenario>/<planner>/seed-<n>.parquet   (and .../_absent/...)
    errors/<scenario>/<planner>/seed-<n>.txt        traceback of an erred episode
    episodes.parquet, baselines.parquet             rebuilt from rows/ at the end of each run
    batch_summary.json                              outcome counts and error reasons

A row file exists only once its episode is complete (trajectory written first), so an interrupted
batch continues with ``resume=True`` without redoing or duplicating finished episodes.
"""

from __future__ import annotations

import math
import re
import sys
import time
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pandas as pd

from sumo_crowd import __version__
from sumo_crowd.errors import UserError
from sumo_crowd.executors import make_executor, run_task
from sumo_crowd.fileio import atomic_write_bytes, atomic_write_json, file_sha256, plain, read_json
from sumo_crowd.results import OUTCOMES, SUMMARY_FIELDS

ABSENT = "_absent"
"""Planner slot of the robot-absent run of a (scenario, seed)."""

ABSENT_COLUMNS = ("disturbance_1_absent", "disturbance_0_5_absent", "disturbance_0_25_absent",
                  "car_time_loss_s_absent")
ROW_COLUMNS = ("episode",) + SUMMARY_FIELDS + ABSENT_COLUMNS
INT_FIELDS = ("seed", "episode", "n_agents", "steps", "near_misses")
# Configuration fields that do not change results: a resumed batch may use other values.
RUNTIME_FIELDS = ("workers", "executor", "scheduler")
MODELS_DIRS = (
    Path(__file__).resolve().parent.parent / "planner" / "predictors" / "models",  # response RNNs
    Path(__file__).resolve().parent / "models",  # models of other simulators (highway-env)
)
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")


def episode_seeds(seed: int, n: int) -> list[int]:
    """``n`` distinct episode seeds derived from ``seed``; the first k are the same for any n >= k."""
    rng = np.random.default_rng(seed)
    out: list[int] = []
    seen: set[int] = set()
    while len(out) < n:
        s = int(rng.integers(0, 2**31 - 1))
        if s not in seen:
            seen.add(s)
            out.append(s)
    return out


@dataclass(frozen=True)
class BatchConfig:
    """What a batch runs. Everything except RUNTIME_FIELDS is part of the batch's identity."""

    scenarios: tuple[str, ...]
    planners: tuple[str, ...]
    episodes: int
    seed: int = 0
    sim: str = "sumo"
    planner_options: dict = field(default_factory=dict)
    scenario_file: str | None = None
    scenario_file_sha256: str | None = None
    with_absent: bool = True

    def __post_init__(self):
        if self.episodes < 1:
            raise UserError(f"--episodes must be at least 1, got {self.episodes}")
        for name in self.scenarios + self.planners:
            if not _NAME_RE.match(name):
                raise UserError(f"name {name!r} is not usable in a results directory (letters, digits, _.+-)")
        for kind, names in (("scenario", self.scenarios), ("planner", self.planners)):
            if not names:
                raise UserError(f"no {kind}s given")
            if len(set(names)) != len(names):
                raise UserError(f"{kind} listed twice: {', '.join(names)}")

    def identity(self) -> dict:
        d = asdict(self)
        d["scenarios"], d["planners"] = list(self.scenarios), list(self.planners)
        return d


@dataclass(frozen=True)
class Task:
    scenario: str
    planner: str  # ABSENT for the robot-absent run
    episode: int
    seed: int

    @property
    def absent(self) -> bool:
        return self.planner == ABSENT

    @property
    def rel(self) -> str:
        return f"{self.scenario}/{self.planner}/seed-{self.seed}"

    def label(self) -> str:
        who = "robot absent" if self.absent else self.planner
        return f"{self.scenario} / {who} / seed {self.seed}"


def plan_tasks(config: BatchConfig) -> list[Task]:
    """All tasks of a batch, robot-absent runs first within each episode index."""
    seeds = episode_seeds(config.seed, config.episodes)
    tasks = []
    for e, s in enumerate(seeds):
        for scen in config.scenarios:
            if config.with_absent:
                tasks.append(Task(scen, ABSENT, e, s))
            tasks.extend(Task(scen, p, e, s) for p in config.planners)
    return tasks


class ResultsDir:
    """File layout of one batch's results (see module docstring)."""

    def __init__(self, root: str | Path):
        self.root = Path(root)

    manifest = property(lambda self: self.root / "manifest.json")

    def row_path(self, t: Task) -> Path:
        return self.root / "rows" / f"{t.rel}.json"

    def trajectory_path(self, t: Task) -> Path:
        return self.root / "trajectories" / f"{t.rel}.parquet"

    def error_path(self, t: Task) -> Path:
        return self.root / "errors" / f"{t.rel}.txt"

    def read_row(self, t: Task) -> dict | None:
        p = self.row_path(t)
        if not p.exists():
            return None
        try:
            return read_json(p)
        except (OSError, ValueError):
            return None  # unreadable: treat as not done (it is rewritten atomically)

    def write_row(self, t: Task, row: dict) -> None:
        atomic_write_json(self.row_path(t), row)


def error_row(task: Task, config: BatchConfig, message: str) -> dict:
    row = {k: math.nan for k in SUMMARY_FIELDS}
    row.update(scenario=task.scenario, planner=task.planner, seed=task.seed, sim=config.sim,
               outcome="error", message=message, n_agents=None, steps=None, near_misses=None)
    return row


def make_row(task: Task, config: BatchConfig, payload: dict) -> dict:
    """The row of a finished task from a worker payload (``ok`` summary or an error)."""
    if payload.get("ok"):
        summary = {k: plain(v) for k, v in payload["summary"].items()}
        row = {k: summary.get(k, math.nan) for k in SUMMARY_FIELDS}
        missing = [k for k in SUMMARY_FIELDS if k not in summary]
        if missing:
            row["message"] = (str(row.get("message") or "") + f" [summary lacked {', '.join(missing)}]").strip()
        if row["outcome"] not in OUTCOMES:
            row = error_row(task, config, f"episode returned unknown outcome {row['outcome']!r}")
    else:
        row = error_row(task, config, payload.get("message") or "unknown error")
    row.update(scenario=task.scenario, planner=task.planner, seed=task.seed)
    row["episode"] = task.episode
    row["wall_time_s"] = float(payload.get("wall_time_s", row.get("wall_time_s", math.nan)))
    return row


# --------------------------------------------------------------------------- running


@dataclass
class BatchResult:
    out: Path
    total: int
    ran: int
    skipped: int
    outcomes: dict
    errors: dict  # message -> count
    episodes: pd.DataFrame

    @property
    def n_errors(self) -> int:
        return int(sum(self.errors.values()))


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
        if any(res.root.iterdir()):
            raise UserError(f"{res.root} exists and is not a batch results directory; choose another --out")
        return None
    old = read_json(res.manifest)
    if old.get("config") != config.identity():
        diff = sorted(k for k in set(old.get("config", {})) | set(config.identity())
                      if old.get("config", {}).get(k) != config.identity().get(k))
        raise UserError(f"{res.root} holds a batch with another configuration (differs in: {', '.join(diff)}); "
                        "choose another --out (finished work is never overwritten)")
    if not resume:
        raise UserError(f"{res.root} already holds this batch; pass --resume to continue it, or choose another --out")
    return old


def run_batch(config: BatchConfig, specs: dict[str, Any], out: str | Path, *, workers: int = 1,
              executor: str = "local", scheduler: str | None = None, resume: bool = False,
              retry_errors: bool = False, episode_fn: Callable | None = None,
              paired_fn: Callable | None = None, backend: str | None = None,
              scenario_info: dict | None = None, progress: bool = True,
              task_timeout_s: float | None = None, max_tasks_per_worker: int | None = 50) -> BatchResult:
    """Run (or continue) a batch and rebuild ``episodes.parquet``.

    ``specs`` maps each scenario name to the object handed to the episode function.
    ``episode_fn(spec, planner, seed, *, with_robot, planner_options, backend)`` returns an object
    with ``summary`` (dict) and ``tracks`` (DataFrame); default ``sumo_crowd.episode.run_episode``.
    ``paired_fn(robot_tracks, absent_tracks) -> dict`` gives the robot-absent disturbance columns.
    """
    res = ResultsDir(out)
    old = check_out_dir(res, config, resume)
    missing = [s for s in config.scenarios if s not in specs]
    if missing:
        raise UserError(f"no scenario definition for: {', '.join(missing)}")
    runtime = {"workers": workers, "executor": executor, "scheduler": scheduler,
               "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    manifest = build_manifest(config, runtime, scenario_info)
    if old:
        manifest["runs"] = old.get("runs", []) + [runtime]
        if old.get("model_checksums") and old["model_checksums"] != manifest["model_checksums"]:
            print(f"warning: model files changed since this batch started ({res.root})", file=sys.stderr)
    else:
        manifest["runs"] = [runtime]
    res.root.mkdir(parents=True, exist_ok=True)
    atomic_write_json(res.manifest, manifest)

    tasks = plan_tasks(config)
    todo = []
    for t in tasks:
        row = res.read_row(t)
        if row is None or (retry_errors and row.get("outcome") == "error"):
            todo.append(t)
    if backend is None:
        from sumo_crowd.worlds import get_world

        backend = get_world(config.sim).default_backend
    jobs = [(t, run_task, (specs[t.scenario], t.planner, t.seed, not t.absent, config.planner_options,
                           backend, episode_fn)) for t in todo]

    ran = 0
    bar = _progress_bar(len(tasks), len(tasks) - len(todo), progress)
    errors_now = 0
    ex = make_executor(executor, workers=workers, scheduler=scheduler, task_timeout_s=task_timeout_s,
                       max_tasks_per_worker=max_tasks_per_worker)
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
    return finalize(res, config, paired_fn=paired_fn, ran=ran, skipped=len(tasks) - len(todo))


def _progress_bar(total: int, initial: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc="episodes", unit="ep", file=sys.stderr,
                dynamic_ncols=True, smoothing=0.1)


def _commit(res: ResultsDir, config: BatchConfig, task: Task, payload: dict) -> None:
    """Write one finished task: trajectory (or traceback) first, then its row (the completion mark)."""
    if payload.get("ok") and payload.get("tracks") is not None:
        atomic_write_bytes(res.trajectory_path(task), payload["tracks"])
    if not payload.get("ok") and payload.get("traceback"):
        atomic_write_bytes(res.error_path(task), payload["traceback"].encode())
    res.write_row(task, make_row(task, config, payload))


def _default_paired_fn(robot_shape: str = "rect"):
    """``(robot_tracks, absent_tracks) -> disturbance dict`` from :mod:`sumo_crowd.metrics`, for a robot
    of body ``robot_shape`` (the world's: a disc in the ORCA world)."""
    try:
        from sumo_crowd.metrics import disturbance_without_robot
    except ImportError:
        return None
    return lambda robot_tracks, absent_tracks: disturbance_without_robot(absent_tracks, robot_tracks,
                                                                         robot_shape=robot_shape)


def _absent_columns(res: ResultsDir, task: Task, row: dict, base: dict | None, paired_fn) -> dict:
    cols = {k: math.nan for k in ABSENT_COLUMNS}
    if base is None or base.get("outcome") == "error" or row.get("outcome") == "error":
        return cols
    cols["car_time_loss_s_absent"] = base.get("car_time_loss_s", math.nan)
    absent = Task(task.scenario, ABSENT, task.episode, task.seed)
    rp, ap = res.trajectory_path(task), res.trajectory_path(absent)
    if paired_fn is None or not rp.exists() or not ap.exists():
        return cols
    d = paired_fn(pd.read_parquet(rp), pd.read_parquet(ap))
    for k in ("disturbance_1", "disturbance_0_5", "disturbance_0_25"):
        if k in d:
            cols[f"{k}_absent"] = plain(d[k])
    return cols


def finalize(res: ResultsDir, config: BatchConfig, *, paired_fn=None, ran: int = 0, skipped: int = 0,
             write_summary: bool = True) -> BatchResult:
    """Fill in robot-absent columns, rebuild ``episodes.parquet`` and ``baselines.parquet``."""
    if paired_fn is None:
        from sumo_crowd.worlds import get_world

        paired_fn = _default_paired_fn(get_world(config.sim).robot_shape)
    rows, bases = [], []
    tasks = plan_tasks(config)
    baselines = {(t.scenario, t.seed): res.read_row(t) for t in tasks if t.absent}
    for t in tasks:
        row = res.read_row(t)
        if row is None:
            continue
        if t.absent:
            bases.append(row)
            continue
        if any(k not in row for k in ABSENT_COLUMNS) or _absent_pending(row, baselines.get((t.scenario, t.seed))):
            try:
                row.update(_absent_columns(res, t, row, baselines.get((t.scenario, t.seed)), paired_fn))
            except Exception as exc:  # noqa: BLE001 - a bad trajectory must not lose the table
                print(f"warning: robot-absent columns of {t.label()}: {exc}", file=sys.stderr)
            res.write_row(t, row)
        rows.append(row)
    episodes = _frame(rows, ROW_COLUMNS)
    atomic_write_bytes(res.root / "episodes.parquet", _parquet_bytes(episodes))
    atomic_write_bytes(res.root / "baselines.parquet", _parquet_bytes(_frame(bases, ("episode",) + SUMMARY_FIELDS)))
    outcomes = Counter(episodes["outcome"]) if len(episodes) else Counter()
    errs = Counter()
    for r in rows + bases:
        if r.get("outcome") == "error":
            errs[(str(r.get("message") or "unknown error").splitlines() or ["unknown error"])[0][:160]] += 1
    summary = {"total_tasks": len(tasks), "finished": len(rows) + len(bases), "ran_now": ran,
               "outcomes": dict(outcomes), "absent_runs": len(bases), "errors": dict(errs.most_common())}
    if write_summary:
        atomic_write_json(res.root / "batch_summary.json", summary)
    return BatchResult(res.root, len(tasks), ran, skipped, dict(outcomes), dict(errs.most_common()), episodes)


def _absent_pending(row: dict, base: dict | None) -> bool:
    """Absent columns are all NaN although both runs now exist (e.g. the baseline finished later)."""
    if base is None or base.get("outcome") == "error" or row.get("outcome") == "error":
        return False
    return all(_isnan(row.get(k)) for k in ABSENT_COLUMNS)


def _isnan(v) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v))


def _frame(rows: list[dict], columns) -> pd.DataFrame:
    df = pd.DataFrame(rows, columns=list(columns))
    for c in INT_FIELDS:
        if c in df:
            df[c] = pd.to_numeric(df[c], errors="coerce").astype("Int64")
    for c in df.columns:
        if c not in INT_FIELDS and c not in ("scenario", "planner", "sim", "outcome", "message"):
            df[c] = pd.to_numeric(df[c], errors="coerce").astype("float64")
    for c in ("scenario", "planner", "sim", "outcome", "message"):
        if c in df:
            df[c] = df[c].fillna("").astype(str)
    return df


def _parquet_bytes(df: pd.DataFrame) -> bytes:
    import io

    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return buf.getvalue()


def load_config(out: str | Path) -> BatchConfig:
    """The configuration stored in a results directory's manifest."""
    res = ResultsDir(out)
    if not res.manifest.exists():
        raise UserError(f"{out} is not a batch results directory (no manifest.json)")
    c = read_json(res.manifest)["config"]
    c["scenarios"], c["planners"] = tuple(c["scenarios"]), tuple(c["planners"])
    return BatchConfig(**c)


def format_summary(result: BatchResult) -> str:
    lines = [f"batch: {result.total} runs in {result.out} ({len(result.episodes)} planner episodes + "
             f"{result.total - len(result.episodes)} robot-absent; {result.ran} run now, {result.skipped} already done)"]
    if result.outcomes:
        lines.append("outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(result.outcomes.items())))
    if result.errors:
        lines.append(f"{result.n_errors} episode(s) erred:")
        lines.extend(f"  {n} x {msg}" for msg, n in result.errors.items())
    else:
        lines.append("no episode erred")
    return "\n".join(lines)
