"""The ORCA world behind the CLI (scenarios, simulate, batch) and its gymnasium envs."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import gymnasium as gym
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


def test_simulate_and_batch_run_orca(tmp_path, capsys):
    assert main(["simulate", "--scenario", "orca_circle", "--planner", "potential-field", "--seed", "1",
                 "--out", str(tmp_path / "sim"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "sim" / "summary.json").read_text())
    assert summary["sim"] == "orca" and summary["n_agents"] == 10
    assert "orca_circle / potential-field / seed 1" in capsys.readouterr().out
    out = tmp_path / "batch"
    assert main(["batch", "--scenarios", "orca_mixed,orca_mixed_blind", "--planners", "straight",
                 "--episodes", "2", "--workers", "1", "--out", str(out), "--no-progress"]) == 0
    df = pd.read_parquet(out / "episodes.parquet")
    assert len(df) == 4 and set(df.sim) == {"orca"} and set(df.outcome) <= {"success", "collision", "timeout"}
    base = pd.read_parquet(out / "baselines.parquet")
    assert len(base) == 4 and set(base.planner) == {"_absent"}
    # the same seed is the same scene with or without the robot, visible or blind
    assert df.groupby("seed").n_agents.nunique().max() == 1


def test_orca_world_refuses_the_gui_clearly(capsys):
    assert main(["simulate", "--scenario", "orca_circle", "--gui", "--out", "/tmp/x-orca-gui"]) == 2
    assert "no GUI" in capsys.readouterr().err
