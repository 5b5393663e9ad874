"""Fault injection (issue 23): every bad value is refused up front with one line and exit code 2, no
input can exhaust the machine, two batches cannot mix their results, and a crash or a damaged file
never goes unnamed. Tiny scenes (the ORCA world, `straight`), fake episodes for the batch engine."""

from __future__ import annotations

import errno
import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import batch_fakes as bf
from sumo_crowd.batch import BatchConfig, episode_seeds, run_batch
from sumo_crowd.batch.config import count_tasks, iter_tasks
from sumo_crowd.batch.lock import LOCK_FILE, BatchLock
from sumo_crowd.cli import main
from sumo_crowd.errors import UserError
from sumo_crowd.limits import EPISODES_MAX

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
ORCA = ["--sim", "orca", "--scenario", "orca_mixed", "--planner", "straight", "--time-limit", "0.6", "--quiet"]


def _code(argv) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # argparse usage error (text where a number belongs)
        return exc.code


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "error:" in lines[0] and "Traceback" not in err, err
    return lines[0]


def _cli(*args, timeout=120, **kw):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "sumo_crowd.cli", *args], capture_output=True, text=True,
                          timeout=timeout, env=env, **kw)


def _fake_batch(cfg, out, **kw):
    kw.setdefault("workers", 1)
    kw.setdefault("progress", False)
    return run_batch(cfg, bf.specs(*cfg.scenarios), out, episode_fn=bf.fake_episode, paired_fn=bf.fake_paired, **kw)


# ------------------------------------------------------------------ 1, 5, 9: numbers where they enter

@pytest.mark.parametrize("argv, needle", [
    (["--iterations", "1000000000"], "--iterations must be an integer in [1, 1000000]"),
    (["--iterations", "0"], "--iterations"),
    (["--budget-ms", "1e12"], "--budget-ms must be a finite number in (0, 60000] ms"),
    (["--budget-ms", "nan"], "--budget-ms"),
    (["--budget-ms", "inf"], "--budget-ms"),
    (["--budget-ms", "-3"], "--budget-ms"),
    (["--seed", "-1"], "--seed must be an integer in [0, 2147483647]"),
    (["--seed", "2147483648"], "--seed"),
    (["--time-limit", "nan"], "--time-limit"),
    (["--time-limit", "0"], "--time-limit"),
])
def test_simulate_refuses_out_of_range_numbers_before_any_work(tmp_path, capsys, argv, needle):
    out = tmp_path / "o"
    assert _code(["simulate", "--scenario", "crosswalk", "--out", str(out), *argv]) == 2
    assert needle in _one_line_error(capsys)
    assert not out.exists()


@pytest.mark.parametrize("argv, needle", [
    (["--episodes", "1000000000"], f"--episodes must be an integer in [1, {EPISODES_MAX}]"),
    (["--seed", "-1"], "--seed"),
    (["--budget-ms", "nan"], "--budget-ms"),
    (["--budget-ms", "inf"], "--budget-ms"),
    (["--iterations", "1000000000"], "--iterations"),
    (["--episode-timeout-s", "0"], "--episode-timeout-s must be a finite number in (0,"),
    (["--episode-timeout-s", "nan"], "--episode-timeout-s"),
    (["--workers", "0"], "--workers"),
])
def test_batch_refuses_out_of_range_numbers_before_any_work(tmp_path, capsys, argv, needle):
    out = tmp_path / "o"
    assert _code(["batch", "--scenarios", "crosswalk", "--planners", "straight", "--out", str(out), *argv]) == 2
    assert needle in _one_line_error(capsys)
    assert not out.exists()


def test_text_where_a_number_belongs_is_a_one_line_usage_error(tmp_path, capsys):
    assert _code(["simulate", "--scenario", "crosswalk", "--out", str(tmp_path), "--budget-ms", "fast"]) == 2
    assert "--budget-ms" in _one_line_error(capsys)


def test_search_tree_is_capped_whatever_the_iteration_budget(monkeypatch):
    monkeypatch.syspath_prepend(str(HERE.parent / "planner"))  # the planner tests' kit
    from mcts_testkit import StaticPredictor, make_obs

    from planner.mcts.config import NODE_AGENT_ROWS_MAX, TREE_NODES_MAX
    from planner.mcts.search import MCTS, SearchConfig
    from planner.types import ActionSet, RobotSpec

    cfg = SearchConfig(iterations=1_000_000, max_nodes=2_000, engine="numpy")
    m = MCTS(StaticPredictor(), cfg, ActionSet(), RobotSpec())
    assert m.iterations_capacity() == 2_000  # not 1 + 40 * 10**6
    res = m.search(make_obs([(5.0, 0.5, 0.0, 0.0)]), np.random.default_rng(0))
    assert m.tree.capacity <= 2 * 2_000 and m.tree.size <= 2_000
    assert res.nodes_expanded <= 2_000 and res.iterations < 1_000_000  # stopped when the tree was full
    crowd = [(3.0 + 0.1 * i, 5.0, 0.0, 0.0) for i in range(400)]  # a crowd gets a smaller tree
    m = MCTS(StaticPredictor(), SearchConfig(iterations=1_000_000, engine="numpy"), ActionSet(), RobotSpec())
    tree = m.start(make_obs(crowd), np.random.default_rng(0))  # sizes the tree (and the predictor's pool)
    assert 1 + 8 * 40 <= tree.capacity and tree.capacity * 400 <= NODE_AGENT_ROWS_MAX
    with pytest.raises(ValueError, match="max_nodes"):
        SearchConfig(max_nodes=TREE_NODES_MAX + 1)
    with pytest.raises(ValueError, match="budget_ms"):
        SearchConfig(budget_ms=float("nan"))
    with pytest.raises(ValueError, match="budget_ms"):
        SearchConfig(budget_ms=float("inf"))


def test_batch_seeds_and_tasks_are_drawn_lazily():
    cfg = BatchConfig(("a",), ("p1", "p2"), EPISODES_MAX, seed=3)
    assert count_tasks(cfg) == EPISODES_MAX * 3
    tasks = iter_tasks(cfg)
    assert not isinstance(tasks, (list, tuple))
    first = [next(tasks) for _ in range(6)]
    assert [t.seed for t in first[::3]] == episode_seeds(3, 2)  # the same seeds as the eager list
    assert episode_seeds(3, 5)[:2] == episode_seeds(3, 2)
    with pytest.raises(UserError, match="--episodes"):
        BatchConfig(("a",), ("p1",), 10**9)
    with pytest.raises(UserError, match="--seed"):
        BatchConfig(("a",), ("p1",), 1, seed=-1)


# ------------------------------------------------------------------ 2: one batch per --out

def test_second_batch_on_a_locked_out_is_refused_naming_the_first(tmp_path):
    out = tmp_path / "res"
    out.mkdir()
    holder = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(f"""
            import sys, time
            sys.path.insert(0, {str(ROOT)!r})
            from sumo_crowd.batch.lock import BatchLock
            with BatchLock({str(out)!r}):
                print("locked", flush=True)
                time.sleep(60)
        """)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        proc = _cli("batch", "--sim", "orca", "--scenarios", "orca_mixed", "--planners", "straight",
                    "--episodes", "1", "--workers", "1", "--no-progress", "--out", str(out))
        assert proc.returncode == 2
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in proc.stderr
        assert f"pid {holder.pid}" in lines[0] and socket.gethostname() in lines[0] and "in use" in lines[0]
        assert not (out / "manifest.json").exists()
        with pytest.raises(UserError, match=f"pid {holder.pid}"):  # the library entry point is locked too
            _fake_batch(BatchConfig(("a",), ("p1",), 1), out)
    finally:
        holder.kill()
        holder.wait()


def test_stale_lock_of_a_dead_run_is_taken_over(tmp_path, capsys):
    out = tmp_path / "res"
    out.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / LOCK_FILE).write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(), "started": "then"}))
    r = _fake_batch(BatchConfig(("a",), ("p1",), 1, seed=1), out)
    assert r.ran == 2 and len(r.episodes) == 1
    assert f"took over the lock of {out} left by pid {dead.pid}" in capsys.readouterr().err
    assert not (out / LOCK_FILE).exists()  # released at the end
    with BatchLock(out), BatchLock(out):  # re-entrant within one process
        assert (out / LOCK_FILE).exists()
    assert not (out / LOCK_FILE).exists()


# ------------------------------------------------------------------ 3: --out checked before any work

WORK = {"simulate": ("sumo_crowd.commands.simulate", "_run"), "batch": ("sumo_crowd.commands.batch", "_run"),
        "collect": ("sumo_crowd.batch.collect", "collect"), "report": ("sumo_crowd.report.builder", "_build")}


@pytest.mark.parametrize("command", list(WORK))
def test_unwritable_or_file_out_is_refused_before_any_work(tmp_path, capsys, monkeypatch, command):
    import importlib

    def no_work(*_a, **_k):
        raise AssertionError(f"{command} started its work before checking --out")

    monkeypatch.setattr(importlib.import_module(WORK[command][0]), WORK[command][1], no_work)
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    results = tmp_path / "results"
    results.mkdir()
    for bad, why in ((a_file, "is not a directory"), (Path("/proc/sumo-crowd-x"), "cannot be created")):
        argv = {"simulate": ["simulate", *ORCA, "--out", str(bad)],
                "batch": ["batch", "--sim", "orca", "--scenarios", "orca_mixed", "--planners", "straight",
                          "--episodes", "1", "--out", str(bad)],
                "collect": ["collect", "--scenario", "crosswalk", "--episodes", "1", "--out", str(bad)],
                "report": ["report", str(results), "--out", str(bad)]}[command]
        assert _code(argv) == 2
        line = _one_line_error(capsys)
        assert why in line and str(bad) in line


# ------------------------------------------------------------------ 4: scenario files

GRID = ROOT / "networks" / "examples" / "grid"


@pytest.mark.parametrize("line, needle", [
    ('v_max = "fast"', "v_max must be a number, got 'fast' (text)"),
    ('time_limit_s = "80"', "time_limit_s must be a number"),
    ("v_max = nan", "v_max must be a finite number"),
    ("v_max = inf", "v_max must be a finite number"),
    ("time_limit_s = -5", "time_limit_s must be in (0, 86400]"),
    ('route_files = "peds.rou.xml"', "route_files must be a list"),
    ("ped_count = [1.5, 3]", "ped_count[0] must be an integer"),
    ("ped_count = [3, 2]", "ped_count must be [low, high]"),
    ("car_count = [0, 100000]", "car_count must be [low, high]"),
    ("goal = [1.0, 2.0, 3.0]", "goal needs 2 values"),
    ("road_vehicle = 1", "road_vehicle must be true or false"),
    ("robot_start_speed = 5.0", "exceeds v_max"),
    ('sumo_options = ["--a", 3]', "sumo_options[1] must be text"),
    ("ped_dawdling = 2.0", "ped_dawdling must be in [0, 1]"),
])
def test_scenario_file_values_are_type_and_range_checked(tmp_path, line, needle):
    from sumo_crowd.worlds.sumo.scenarios import load_scenario_toml

    key = line.split(" = ")[0]
    text = "\n".join(ln for ln in (GRID / "grid.toml").read_text().splitlines() if not ln.startswith(key + " "))
    path = GRID.parent / f".fault-{os.getpid()}-{key}.toml"  # next to the grid's files (relative paths)
    try:
        path.write_text(text.replace('network = "', 'network = "grid/').replace('"peds.rou.xml", "cars.rou.xml"',
                                                                              '"grid/peds.rou.xml", "grid/cars.rou.xml"')
                        + "\n" + line.replace('"peds.rou.xml"', '"grid/peds.rou.xml"') + "\n")
        with pytest.raises(UserError) as exc:
            load_scenario_toml(path)
        assert needle in str(exc.value) and path.name in str(exc.value)
    finally:
        path.unlink()


def test_every_scenario_key_has_a_rule():
    from sumo_crowd.worlds.sumo.scenario_schema import SchemaError, check_value
    from sumo_crowd.worlds.sumo.scenarios import _TOML_KEYS

    for key in _TOML_KEYS:
        with pytest.raises(SchemaError) as exc:
            check_value(key, {"a": 1})  # a table is no value of any key
        assert "no rule" not in str(exc.value)


# ------------------------------------------------------------------ 6: unclean exits

def test_resume_with_a_damaged_manifest_is_one_line(tmp_path, capsys):
    out = tmp_path / "res"
    _fake_batch(BatchConfig(("a",), ("p1",), 1), out)
    (out / "manifest.json").write_text('{"config": {"scenarios": ["a"]')  # torn
    assert _code(["batch", "--out", str(out), "--resume", "--no-progress"]) == 2
    line = _one_line_error(capsys)
    assert "manifest.json is damaged" in line
    with pytest.raises(UserError, match="manifest.json is damaged"):
        _fake_batch(BatchConfig(("a",), ("p1",), 1), out, resume=True)
    assert _code(["report", str(out)]) == 2
    assert "manifest.json" in _one_line_error(capsys)


def test_resume_of_a_directory_without_a_batch_is_refused(tmp_path, capsys):
    out = tmp_path / "res"  # e.g. a batch interrupted before it wrote its manifest
    assert _code(["batch", "--out", str(out), "--resume", "--no-progress"]) == 2
    assert "holds no batch to continue" in _one_line_error(capsys)
    assert not out.exists()  # and no default batch of every scenario and planner was started


def test_full_disk_leaves_no_part_of_an_episode(tmp_path, capsys, monkeypatch):
    import sumo_crowd.episode.loop as episode

    out = tmp_path / "ep"

    def full(_obj, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(episode, "strict_json", full)  # the summary, written last, hits the full disk
    assert _code(["simulate", *ORCA, "--out", str(out)]) == 2
    line = _one_line_error(capsys)
    assert "No space left on device" in line and "nothing of it was written" in line
    assert not out.exists()  # no trajectory without its summary, no temporary file: the empty --out is gone too


def test_an_interrupted_write_leaves_files_without_their_mark_and_the_next_run_replaces_them(tmp_path, capsys):
    from sumo_crowd.fileio import atomic_write_group

    out = tmp_path / "ep"
    out.mkdir()
    (out / "trajectory.parquet").write_bytes(b"half")  # a crash between the moves: no summary.json
    assert _code(["simulate", *ORCA, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "incomplete episode" in err and "trajectory.parquet" in err
    assert json.loads((out / "summary.json").read_text())["outcome"] in ("timeout", "success", "collision")
    pd.read_parquet(out / "trajectory.parquet")

    def boom(_p):
        raise OSError(errno.EIO, "I/O error")

    with pytest.raises(OSError):  # a failing writer: the old complete group stays as it was
        atomic_write_group(out, {"trajectory.parquet": lambda p: Path(p).write_bytes(b"new"),
                                 "summary.json": boom}, mark="summary.json")
    assert (out / "summary.json").exists() and (out / "trajectory.parquet").read_bytes() != b"new"
    assert not [p for p in os.listdir(out) if p.endswith(".tmp")]


def test_ctrl_c_on_a_batch_exits_cleanly_and_resume_finishes_it(tmp_path):
    out = tmp_path / "res"
    script = textwrap.dedent(f"""
        import signal, sys
        # Ctrl-C's disposition in a terminal: a suite run in the background (nohup, `cmd &`) would hand
        # this process an ignored SIGINT, which Python keeps ignored
        signal.signal(signal.SIGINT, signal.default_int_handler)
        sys.path.insert(0, {str(HERE)!r}); sys.path.insert(0, {str(ROOT)!r})
        import batch_fakes as bf
        from sumo_crowd.batch import BatchConfig, run_batch
        if __name__ == "__main__":
            try:
                run_batch(BatchConfig(("a",), ("p1",), 6, seed=2), bf.specs("a", sleep=0.3), {str(out)!r},
                          workers=2, episode_fn=bf.fake_episode, paired_fn=bf.fake_paired, progress=False)
            except KeyboardInterrupt:
                print("interrupted", file=sys.stderr)
                sys.exit(130)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], start_new_session=True, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list((out / "rows").rglob("*.json"))) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert not (out / LOCK_FILE).exists()
    r = _fake_batch(BatchConfig(("a",), ("p1",), 6, seed=2), out, resume=True)
    assert r.total == 12 and len(r.episodes) == 6 and (r.episodes.outcome != "error").all()


# ------------------------------------------------------------------ 7: nothing skipped silently

def test_resume_names_and_reruns_a_damaged_row_and_a_damaged_trajectory(tmp_path, capsys):
    out = tmp_path / "res"
    cfg = BatchConfig(("a",), ("p1",), 2, seed=4)
    _fake_batch(cfg, out)
    capsys.readouterr()
    s0, s1 = episode_seeds(4, 2)
    row = out / "rows" / "a" / "p1" / f"seed-{s0}.json"
    traj = out / "trajectories" / "a" / "p1" / f"seed-{s1}.parquet"
    row.write_text('{"outcome": "succ')
    traj.write_bytes(b"PAR1 torn")
    leftover = out / "rows" / "a" / "p1" / f".seed-{s0}.json.999999.0123abcd.tmp"
    leftover.write_text("{}")
    r = _fake_batch(cfg, out, resume=True)
    err = capsys.readouterr().err
    assert r.ran == 2 and len(r.episodes) == 2
    assert f"rows/a/p1/seed-{s0}.json is damaged" in err and f"trajectories/a/p1/seed-{s1}.parquet is damaged" in err
    assert "set aside as" in err and "runs again" in err
    assert "removed 1 temporary file(s)" in err and leftover.name in err and not leftover.exists()
    assert row.with_name(row.name + ".damaged").exists() and traj.with_name(traj.name + ".damaged").exists()
    pd.read_parquet(traj)  # rewritten whole
    assert json.loads(row.read_text())["outcome"] != "error"


def test_report_names_a_damaged_row_and_a_damaged_trajectory(tmp_path, capsys):
    from sumo_crowd.report.builder import load_results

    out = tmp_path / "res"
    cfg = BatchConfig(("a",), ("p1", "p2"), 2, seed=6)
    _fake_batch(cfg, out)
    s0, s1 = episode_seeds(6, 2)
    (out / "episodes.parquet").unlink()  # the report rebuilds it from rows/
    (out / "rows" / "a" / "p2" / f"seed-{s0}.json").write_text("not json")
    (out / "trajectories" / "a" / "p1" / f"seed-{s1}.parquet").write_bytes(b"garbage")
    capsys.readouterr()
    notes: list[str] = []
    episodes, _ = load_results(out, notes)
    assert len(episodes) == 3
    text = "\n".join(notes)
    assert f"rows/a/p2/seed-{s0}.json is damaged" in text and "left out of this report" in text
    assert f"trajectories/a/p1/seed-{s1}.parquet is damaged" in text
    assert f"seed-{s0}.json is damaged" in capsys.readouterr().err


def test_simulate_removes_a_dead_writers_temporary_files(tmp_path, capsys):
    out = tmp_path / "ep"
    out.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = out / f".summary.json.{dead.pid}.deadbeef.tmp"
    stale.write_text("{")
    assert _code(["simulate", *ORCA, "--out", str(out)]) == 0
    assert not stale.exists() and stale.name in capsys.readouterr().err


# ------------------------------------------------------------------ 9: small ones

def test_simulate_refuses_to_overwrite_an_episode_unless_forced_and_writes_strict_json(tmp_path, capsys):
    out = tmp_path / "ep"
    assert _code(["simulate", *ORCA, "--out", str(out)]) == 0
    capsys.readouterr()
    before = (out / "summary.json").read_bytes()
    assert _code(["simulate", *ORCA, "--seed", "1", "--out", str(out)]) == 2
    assert "already holds an episode" in _one_line_error(capsys) and (out / "summary.json").read_bytes() == before
    assert _code(["simulate", *ORCA, "--seed", "1", "--out", str(out), "--force"]) == 0

    def no_constants(name):
        raise AssertionError(f"summary.json holds {name}, which is not JSON")

    summary = json.loads((out / "summary.json").read_text(), parse_constant=no_constants)
    assert summary["seed"] == 1
    assert summary["time_to_goal_s"] is None or summary["outcome"] == "success"  # NaN became null


@pytest.mark.parametrize("action", [3.7, -1, 25, True, np.float64(2.0), "3", [1, 2]])
def test_gym_env_refuses_an_action_outside_its_space(action):
    from world_fakes import FakeSim, FakeSpec

    from sumo_crowd.env import SumoCrowdEnv

    env = SumoCrowdEnv(FakeSpec(n_random=2), sim=FakeSim(), max_agents=3)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be an integer index"):
        env.step(action)
    env.step(np.int64(3))  # a valid one still steps
    env.close()


@pytest.mark.parametrize("kw", [{"max_agents": 0}, {"max_agents": 2.5}, {"time_limit_s": float("nan")},
                                {"time_limit_s": -1.0}, {"collision_penalty": float("inf")}])
def test_gym_env_refuses_bad_constructor_numbers(kw):
    from world_fakes import FakeSim, FakeSpec

    from sumo_crowd.env import SumoCrowdEnv

    with pytest.raises(ValueError):
        SumoCrowdEnv(FakeSpec(n_random=2), sim=FakeSim(), **kw)
