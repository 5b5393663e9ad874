"""Batch engine with an injected fake episode function: seeds, resume, crashes, atomic rows."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest

import batch_fakes as bf
from sumo_crowd.batch import (
    ABSENT,
    ABSENT_COLUMNS,
    BatchConfig,
    ResultsDir,
    Task,
    atomic_write_bytes,
    episode_seeds,
    plan_tasks,
    run_batch,
)
from sumo_crowd.errors import UserError
from sumo_crowd.episode.results import SUMMARY_FIELDS

HERE = Path(__file__).resolve().parent


def _run(cfg, out, specs=None, **kw):
    kw.setdefault("workers", 2)
    kw.setdefault("progress", False)
    return run_batch(cfg, specs or bf.specs(*cfg.scenarios), out, episode_fn=bf.fake_episode,
                     paired_fn=bf.fake_paired, **kw)


def test_seeds_are_deterministic_prefix_stable_and_shared_by_planners():
    assert episode_seeds(7, 5) == episode_seeds(7, 5)
    assert episode_seeds(7, 3) == episode_seeds(7, 5)[:3]
    assert episode_seeds(7, 5) != episode_seeds(8, 5)
    assert len(set(episode_seeds(7, 50))) == 50
    tasks = plan_tasks(BatchConfig(("a", "b"), ("p", "q"), 3, seed=7))
    assert len(tasks) == 2 * 3 * 3  # (absent + 2 planners) per scenario and episode
    for e, s in enumerate(episode_seeds(7, 3)):
        assert {t.seed for t in tasks if t.episode == e} == {s}
    assert sum(t.planner == ABSENT for t in tasks) == 6


def test_batch_rows_trajectories_manifest_and_absent_columns(tmp_path):
    cfg = BatchConfig(("a", "b"), ("p1", "p2"), 2, seed=3, planner_options={"iterations": 10})
    r = _run(cfg, tmp_path / "out")
    assert r.n_errors == 0 and r.ran == 12
    ep = pd.read_parquet(tmp_path / "out" / "episodes.parquet")
    assert len(ep) == 8
    assert list(ep.columns)[: len(SUMMARY_FIELDS) + 1] == ["episode", *SUMMARY_FIELDS]
    assert set(ABSENT_COLUMNS) <= set(ep.columns)
    # every planner of an episode index faced the same seed
    assert (ep.groupby(["scenario", "episode"]).seed.nunique() == 1).all()
    res = ResultsDir(tmp_path / "out")
    for row in ep.itertuples():
        t = Task(row.scenario, row.planner, row.episode, row.seed)
        assert res.trajectory_path(t).exists()
        # robot-absent disturbance recomputed by hand from the two trajectory files
        a = res.trajectory_path(Task(row.scenario, ABSENT, row.episode, row.seed))
        want = bf.fake_paired(pd.read_parquet(res.trajectory_path(t)), pd.read_parquet(a))
        assert row.disturbance_0_25_absent == pytest.approx(want["disturbance_0_25"])
    base = pd.read_parquet(tmp_path / "out" / "baselines.parquet")
    assert len(base) == 4 and (base.planner == ABSENT).all()
    m = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert m["config"]["planner_options"] == {"iterations": 10}
    assert m["versions"]["sumo_crowd"] and m["seeds"] == episode_seeds(3, 2)
    assert "model_checksums" in m


def test_worker_death_marks_only_that_episode(tmp_path):
    cfg = BatchConfig(("a",), ("p1", "p2"), 3, seed=1)
    s = episode_seeds(1, 3)
    specs = bf.specs("a")
    specs["a"]["die"] = [["p2", s[0]]]
    specs["a"]["segfault"] = [["p1", s[2]]]
    specs["a"]["raise"] = [["p1", s[1]]]
    r = _run(cfg, tmp_path / "out", specs)
    ep = r.episodes.set_index(["planner", "seed"])
    assert len(ep) == 6
    assert ep.loc[("p2", s[0]), "outcome"] == "error"
    assert "exited with code 3" in ep.loc[("p2", s[0]), "message"]
    assert ep.loc[("p1", s[2]), "outcome"] == "error"
    assert "SIGSEGV" in ep.loc[("p1", s[2]), "message"]
    assert "simulated SUMO failure" in ep.loc[("p1", s[1]), "message"]
    assert (ResultsDir(tmp_path / "out").root / "errors" / "a" / "p1" / f"seed-{s[1]}.txt").exists()
    ok = ep.drop([("p2", s[0]), ("p1", s[2]), ("p1", s[1])])
    assert (ok.outcome != "error").all()
    assert r.n_errors == 3 and sum(r.errors.values()) == 3
    assert json.loads((tmp_path / "out" / "batch_summary.json").read_text())["errors"]


def test_resume_does_not_redo_or_duplicate(tmp_path):
    cfg = BatchConfig(("a",), ("p1", "p2"), 3, seed=2)
    out = tmp_path / "out"
    _run(cfg, out, workers=1)
    res = ResultsDir(out)
    tasks = plan_tasks(cfg)
    kept = {t: res.row_path(t).read_bytes() for t in tasks[:5]}
    mtimes = {t: res.row_path(t).stat().st_mtime_ns for t in kept}
    for t in tasks[5:]:  # as if the batch had been stopped after 5 episodes
        res.row_path(t).unlink()
    (res.row_path(tasks[0]).parent / ".seed-1.json.1.abc.tmp").write_text("{partial")  # a torn write
    with pytest.raises(UserError, match="--resume"):
        _run(cfg, out)
    r = _run(cfg, out, resume=True)
    assert r.ran == len(tasks) - 5 and r.skipped == 5
    for t in kept:
        assert res.row_path(t).stat().st_mtime_ns == mtimes[t] and res.row_path(t).read_bytes() == kept[t]
    ep = pd.read_parquet(out / "episodes.parquet")
    assert len(ep) == 6 and not ep.duplicated(["scenario", "planner", "seed"]).any()
    r2 = _run(cfg, out, resume=True)
    assert r2.ran == 0 and len(r2.episodes) == 6


def test_resume_after_killed_batch_process(tmp_path):
    """SIGKILL the whole batch mid-way (machine loss); --resume finishes it without duplicates."""
    out = tmp_path / "out"
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(HERE)!r})
        import batch_fakes as bf
        from sumo_crowd.batch import BatchConfig, run_batch
        if __name__ == "__main__":
            cfg = BatchConfig(("a",), ("p1", "p2"), 4, seed=5)
            run_batch(cfg, bf.specs("a", sleep=0.4), {str(out)!r}, workers=1, episode_fn=bf.fake_episode,
                      paired_fn=bf.fake_paired, progress=False)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], start_new_session=True)
    rows = out / "rows"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list(rows.rglob("*.json"))) < 3:
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done = len(list(rows.rglob("*.json")))
    assert 3 <= done < 12
    cfg = BatchConfig(("a",), ("p1", "p2"), 4, seed=5)
    r = _run(cfg, out, bf.specs("a", sleep=0.4), resume=True)
    assert r.ran == 12 - done
    ep = pd.read_parquet(out / "episodes.parquet")
    assert len(ep) == 8 and not ep.duplicated(["planner", "seed"]).any()
    assert (ep.outcome != "error").all()


def test_other_configuration_in_out_dir_is_refused(tmp_path):
    out = tmp_path / "out"
    _run(BatchConfig(("a",), ("p1",), 1, seed=0), out, workers=1)
    before = sorted(p.name for p in (out / "rows").rglob("*"))
    with pytest.raises(UserError, match="another configuration"):
        _run(BatchConfig(("a",), ("p1",), 1, seed=1), out, resume=True)
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "file.txt").write_text("x")
    with pytest.raises(UserError, match="not a batch results directory"):
        _run(BatchConfig(("a",), ("p1",), 1), tmp_path / "junk")
    assert sorted(p.name for p in (out / "rows").rglob("*")) == before


def test_resume_with_more_episodes_grows_the_batch_and_keeps_the_first_seeds(tmp_path):
    out = tmp_path / "out"
    small = BatchConfig(("a",), ("p1",), 2, seed=3)
    _run(small, out, workers=1)
    res = ResultsDir(out)
    kept = {t: res.row_path(t).read_bytes() for t in plan_tasks(small)}
    big = BatchConfig(("a",), ("p1",), 4, seed=3)
    with pytest.raises(UserError, match="--resume|another configuration"):
        _run(big, out)
    r = _run(big, out, resume=True)
    assert r.skipped == len(kept) and r.ran == len(plan_tasks(big)) - len(kept)
    assert all(res.row_path(t).read_bytes() == b for t, b in kept.items())
    ep = pd.read_parquet(out / "episodes.parquet")
    assert sorted(ep.seed) == sorted(episode_seeds(3, 4))
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["episodes"] == 4 and len(manifest["runs"]) == 2
    with pytest.raises(UserError, match="another configuration"):  # fewer is not the same batch
        _run(small, out, resume=True)


def test_resume_with_more_planners_and_scenarios_runs_only_the_new_episodes(tmp_path):
    out = tmp_path / "out"
    small = BatchConfig(("a",), ("p1",), 2, seed=3)
    _run(small, out, workers=1)
    res = ResultsDir(out)
    kept = {t: res.row_path(t).read_bytes() for t in plan_tasks(small)}
    big = BatchConfig(("a", "b"), ("p1", "p2"), 2, seed=3)
    r = _run(big, out, resume=True)
    assert r.skipped == len(kept) and r.ran == len(plan_tasks(big)) - len(kept)
    assert all(res.row_path(t).read_bytes() == b for t, b in kept.items())  # the absent runs are shared
    ep = pd.read_parquet(out / "episodes.parquet")
    assert sorted(set(ep.planner)) == ["p1", "p2"] and sorted(set(ep.scenario)) == ["a", "b"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["planners"] == ["p1", "p2"] and len(manifest["runs"]) == 2
    with pytest.raises(UserError, match="another configuration"):  # dropping a planner is another batch
        _run(BatchConfig(("a", "b"), ("p2",), 2, seed=3), out, resume=True)
    with pytest.raises(UserError, match="another configuration"):  # so is fewer episodes with more planners
        _run(BatchConfig(("a", "b"), ("p1", "p2", "p3"), 1, seed=3), out, resume=True)


def test_atomic_write_keeps_old_file_when_write_fails(tmp_path, monkeypatch):
    target = tmp_path / "rows" / "x.json"
    atomic_write_bytes(target, b"old")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError):
        atomic_write_bytes(target, b"new")
    assert target.read_bytes() == b"old"
    assert [p.name for p in target.parent.iterdir()] == ["x.json"]  # no temp file left behind


def test_bad_config_is_a_user_error():
    with pytest.raises(UserError):
        BatchConfig(("a",), ("p",), 0)
    with pytest.raises(UserError):
        BatchConfig(("a", "a"), ("p",), 1)
    with pytest.raises(UserError):
        BatchConfig(("../x",), ("p",), 1)


def test_batch_writes_each_episodes_decisions_beside_its_trajectory(tmp_path):
    from sumo_crowd.episode.decisions import read_decisions

    cfg = BatchConfig(("a",), ("p1",), 2, seed=3)
    _run(cfg, tmp_path / "out", bf.specs("a", plans=True), workers=1)
    res = ResultsDir(tmp_path / "out")
    for t in plan_tasks(cfg):
        f = res.decisions_path(t)
        assert f.name == f"seed-{t.seed}.decisions.parquet" and f.parent == res.trajectory_path(t).parent
        if t.absent:
            assert not f.exists()
            continue
        d = read_decisions(f)
        tracks = pd.read_parquet(res.trajectory_path(t))
        want = bf.plans_from_tracks(tracks)
        assert len(d) == len(want) > 0
        assert set(d.agent_id) == set(tracks.agent_id)
