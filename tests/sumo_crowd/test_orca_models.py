"""The shipped ORCA Experiment 1 pair (issue 22): ``orca_mixed_none`` and ``orca_mixed_social_dt1`` share one
training run's data and split, so `evaluate-predictor` can compare them on any held-out ORCA set."""

from __future__ import annotations

import math

import pandas as pd

from planner.predictors import checkpoint
from sumo_crowd.cli import main
from sumo_crowd.models import MODELS_DIR


def test_the_shipped_pair_shares_data_split_and_inputs():
    none, none_meta = checkpoint.load(MODELS_DIR / "orca_mixed_none")
    dt1, dt1_meta = checkpoint.load(MODELS_DIR / "orca_mixed_social_dt1")
    assert none.config.lookahead is None and dt1.config.lookahead == 1
    assert none_meta["dt"] == dt1_meta["dt"] == 0.25
    assert none_meta["data"]["hash"] == dt1_meta["data"]["hash"]
    assert none_meta["split"]["train"] == dt1_meta["split"]["train"] and none_meta["split"]["val"] == dt1_meta["split"]["val"]
    for cfg in (none.config, dt1.config):
        assert cfg.agent_frame and cfg.social
    assert dt1.config.robot_vel and dt1.config.robot_prox and not none.config.uses_robot
    assert none_meta["training"]["mirror"] and dt1_meta["training"]["mirror"]


def test_experiment_1_reruns_on_fresh_orca_scenes(tmp_path):
    data = tmp_path / "heldout"
    assert main(["collect", "--sim", "orca", "--scenario", "orca_mixed", "--episodes", "2", "--seed", "7",
                 "--out", str(data), "--workers", "1", "--quiet"]) == 0
    out = tmp_path / "eval"
    assert main(["evaluate-predictor", "--data", str(data), "--checkpoint", str(MODELS_DIR / "orca_mixed_none"),
                 str(MODELS_DIR / "orca_mixed_social_dt1"), "--threads", "1", "--bootstrap", "100",
                 "--stride", "4", "--out", str(out)]) == 0
    metrics = pd.read_csv(out / "metrics.csv")
    rnn = metrics[(metrics.model == "rnn") & (metrics.subset == "all")]
    assert set(rnn.lookahead.astype(str)) == {"none", "1"}
    assert all(math.isfinite(v) and 0 < v < 1.0 for v in rnn.ade)
    diffs = pd.read_csv(out / "diffs.csv")
    assert ((diffs.model == "rnn 1") & (diffs.baseline == "rnn none")).any()
