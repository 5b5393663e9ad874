"""The ORCA world behind the CLI (scenarios, simulate, batch) and its gymnasium envs."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from gymnasium.utils.env_checker import check_env

from sumo_crowd.cli import main
from sumo_crowd.env import ENV_IDS

ORCA_ENVS = {k: v for k, v in ENV_IDS.items() if k.startswith("orca_")}


def test_scenarios_lists_the_orca_world():
    out = subprocess.run([sys.executable, "-m", "sumo_crowd.cli", "scenarios"], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    rows = {ln.split()[0]: ln.split()[1] for ln in out.stdout.splitlines()}
    for name in ORCA_ENVS:
        assert rows[name] == "[orca]"


@pytest.mark.parametrize("scenario", sorted(ORCA_ENVS))
def test_registered_orca_envs_pass_check_env(scenario):
    env = gym.make(ORCA_ENVS[scenario]).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*alternative render modes.*")
        check_env(env)
    obs, info = env.reset(seed=2)
    assert obs["mask"].sum() >= 2 and env.action_space.n == 25
    done, steps = False, 0
    while not done:
        obs, reward, term, trunc, info = env.step(22)  # +0.05 m/s, straight on
        done, steps = term or trunc, steps + 1
    assert info["outcome"] in ("success", "collision", "timeout") and steps <= 96
    env.close()
    env.close()


def test_simulate_batch_and_fig4_run_orca(tmp_path, capsys):
    from sumo_crowd.report.fig4 import main as fig4

    assert main(["simulate", "--scenario", "orca_circle", "--planner", "potential-field", "--seed", "1",
                 "--out", str(tmp_path / "sim"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "sim" / "summary.json").read_text())
    assert summary["sim"] == "orca" and summary["n_agents"] == 10
    assert "orca_circle / potential-field / seed 1" in capsys.readouterr().out
    out = tmp_path / "batch"
    assert main(["batch", "--scenarios", "orca_mixed_blind,orca_oncoming_group,orca_circle", "--planners",
                 "straight,straight-holonomic", "--episodes", "1", "--workers", "1", "--out", str(out),
                 "--no-progress"]) == 0
    df = pd.read_parquet(out / "episodes.parquet")
    assert len(df) == 6 and set(df.sim) == {"orca"} and set(df.outcome) <= {"success", "collision", "timeout"}
    base = pd.read_parquet(out / "baselines.parquet")
    assert len(base) == 3 and set(base.planner) == {"_absent"}
    assert df.groupby("scenario").n_agents.nunique().max() == 1  # one scene per seed for every planner
    blind = df[df.scenario == "orca_mixed_blind"]  # humans blind to the robot: its run and the absent run agree
    for k in ("disturbance_1", "disturbance_0_5", "disturbance_0_25"):
        np.testing.assert_allclose(blind[k], blind[f"{k}_absent"], equal_nan=True)
    png = tmp_path / "fig4.png"
    assert fig4([str(out), "--out", str(png)]) == 0
    assert png.stat().st_size > 20_000
    assert fig4([str(tmp_path), "--out", str(png)]) == 2  # not a results directory: one line, exit 2
    assert "no manifest.json" in capsys.readouterr().err


def test_orca_world_refuses_the_gui_clearly(capsys):
    assert main(["simulate", "--scenario", "orca_circle", "--gui", "--out", "/tmp/x-orca-gui"]) == 2
    assert "no GUI" in capsys.readouterr().err

