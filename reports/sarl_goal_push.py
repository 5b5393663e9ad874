"""Investigation: does the authors' "push human goals away from the robot's goal" rule explain SARL's
extra timeouts in their testbed?

    python reports/sarl_goal_push.py [--episodes 500] [--planner sarl] [--out runs/sarl-push.parquet]

Runs ``--planner`` on ``orca_mixed`` scenes of the batch seeds (``episode_seeds(0, n)``) with one change
to each scene: every human goal within a 1.5 m box (|dx| < 1.5 and |dy| < 1.5) of the robot's goal is
moved by 2 m in x and in y, as the authors' CrowdNav fork does in ``generate_*_human(robot_goal=...)``,
including its slip of using the goal's x for the y direction (``gy += sign(gy - robot_goal[0]) * 2``).
The ORCA world itself is not changed: the scene generator is wrapped for this process only. Prints the
outcome counts and the per-seed pairing against an unchanged batch (``--paired BATCH_DIR``).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

import numpy as np
import pandas as pd

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))  # this checkout's packages


def push(scene):
    g, rg = scene.human_goal.copy(), scene.robot_goal
    near = (np.abs(g[:, 0] - rg[0]) < 1.5) & (np.abs(g[:, 1] - rg[1]) < 1.5)
    g[near, 0] += np.sign(g[near, 0] - rg[0]) * 2.0
    g[near, 1] += np.sign(g[near, 1] - rg[0]) * 2.0
    return replace(scene, human_goal=g), int(near.sum())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=500)
    ap.add_argument("--planner", default="sarl")
    ap.add_argument("--paired", help="a batch dir with the same planner on the unchanged scenes (seed 0)")
    ap.add_argument("--out", default="runs/sarl-push.parquet")
    args = ap.parse_args()
    import sumo_crowd.sim.orca as orca
    from sumo_crowd.batch import episode_seeds
    from sumo_crowd.episode import run_episode
    from sumo_crowd.sim.orca_scenes import make_orca_scenario

    original = orca.generate_scene
    moved = {}

    def generate(spec, seed):
        scene, n = push(original(spec, seed))
        moved[int(seed)] = n
        return scene

    orca.generate_scene = generate
    spec = make_orca_scenario("orca_mixed")
    rows = []
    for seed in episode_seeds(0, args.episodes):
        s = run_episode(spec, args.planner, seed, sim=orca.OrcaSimulator()).summary
        rows.append({"seed": seed, "outcome": s["outcome"], "n_agents": s["n_agents"], "moved_goals": moved[seed]})
    df = pd.DataFrame(rows)
    df.to_parquet(args.out)
    print(f"{args.planner} with the fork's goal push, {len(df)} episodes: {df.outcome.value_counts().to_dict()}; "
          f"episodes with a moved goal: {(df.moved_goals > 0).sum()}")
    if args.paired:
        base = pd.read_parquet(f"{args.paired}/episodes.parquet")
        base = base[base.planner == args.planner][["seed", "outcome"]].rename(columns={"outcome": "unchanged"})
        both = df.merge(base, on="seed")
        print(pd.crosstab(both.unchanged, both.outcome, rownames=["unchanged scenes"], colnames=["pushed goals"]))


if __name__ == "__main__":
    main()
