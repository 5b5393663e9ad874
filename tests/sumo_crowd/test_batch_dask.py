"""The Dask executor on a 2-worker LocalCluster (loopback): two tiny episodes, and a dying worker."""

from __future__ import annotations

import pandas as pd
import pytest

import batch_fakes as bf
from sumo_crowd.batch import BatchConfig, episode_seeds, run_batch

pytest.importorskip("distributed")  # a declared dependency; this only guards a broken install


def test_dask_local_cluster_runs_and_survives_a_dying_worker(tmp_path):
    cfg = BatchConfig(("a",), ("p1", "p2"), 2, seed=4, with_absent=False)
    s = episode_seeds(4, 2)
    specs = bf.specs("a")
    specs["a"]["die"] = [["p2", s[1]]]
    r = run_batch(cfg, specs, tmp_path / "out", workers=2, executor="dask", episode_fn=bf.fake_episode,
                  paired_fn=bf.fake_paired, progress=False)
    ep = pd.read_parquet(tmp_path / "out" / "episodes.parquet").set_index(["planner", "seed"])
    assert len(ep) == 4
    assert ep.loc[("p2", s[1]), "outcome"] == "error"
    assert "worker process died" in ep.loc[("p2", s[1]), "message"]
    assert (ep.drop(("p2", s[1])).outcome != "error").all()
    assert r.n_errors == 1
    # same episodes as the local executor gives
    r2 = run_batch(cfg, specs, tmp_path / "local", workers=1, episode_fn=bf.fake_episode, progress=False)
    local = r2.episodes.set_index(["planner", "seed"])
    cols = ["outcome", "path_length_m", "plan_ms_mean"]
    pd.testing.assert_frame_equal(ep.loc[local.index, cols], local[cols])


def test_batch_on_an_existing_scheduler_uses_the_checked_client(tmp_path):
    from distributed import LocalCluster

    cfg = BatchConfig(("a",), ("p1",), 2, seed=4, with_absent=False)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        r = run_batch(cfg, bf.specs("a"), tmp_path / "out", workers=1, executor="dask",
                      scheduler=cluster.scheduler_address, episode_fn=bf.fake_episode, progress=False)
    assert r.ran == 2 and r.n_errors == 0
