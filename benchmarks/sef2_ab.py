"""Seed-by-seed A/B of a candidate batch's planner against a baseline batch's planners, on the same seeds:
robot-caused disturbance, path length, success, collisions (docs/sef2.md).

    PYTHONPATH=. python benchmarks/sef2_ab.py BASELINE_DIR CANDIDATE_DIR [--candidate mcts-rnn-sef2]
        [--against mcts-rnn,mcts-rnn-sef2] [--label w4]

Reads both batches' ``episodes.parquet`` (``sumo-crowd batch``, with robot-absent runs). Per (scenario,
seed): the robot-caused disturbance is ``disturbance_0_5 - disturbance_0_5_absent`` (the share of agent-steps
within 2 m of the robot with |acceleration| > 0.5 m/s², minus the same places and times with the robot
absent); seeds where either side has none (no agent near) are left out of that comparison. Against each
baseline planner it prints one Markdown row:

- robot-caused disturbance, mean [95 % bootstrap interval over seeds] of both sides, the relative change of
  the candidate's mean against the baseline's (paired bootstrap of seeds) and the sign test (two-sided,
  exact binomial; ties dropped);
- the path-length ratio (mean over seeds both succeed, paired bootstrap interval);
- success and collisions (Wilson 95 %), robot-at-fault collisions (``sumo_crowd.report.tables.at_fault``).

It also checks that both batches' robot-absent runs are the same seed by seed (same world, same seeds:
they should be), and ends with ``RESULT {json}``.
"""

from __future__ import annotations

import argparse
import json
import sys
from math import comb
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's packages

from sumo_crowd.report.stats import wilson  # noqa: E402
from sumo_crowd.report.tables import at_fault  # noqa: E402

KEY = ["scenario", "seed"]
BOOT = 4000


def sign_p(wins: int, losses: int) -> float:
    """Two-sided exact sign test of ``wins`` against ``losses`` (ties left out)."""
    n = wins + losses
    if n == 0:
        return 1.0
    k = min(wins, losses)
    return min(1.0, 2.0 * sum(comb(n, i) for i in range(k + 1)) / 2.0**n)


def load(run_dir: str, planner: str) -> pd.DataFrame:
    df = pd.read_parquet(Path(run_dir) / "episodes.parquet")
    df = df[df.planner == planner].copy()
    if df.empty:
        raise SystemExit(f"no episodes of {planner} in {run_dir}")
    df["rc05"] = df.disturbance_0_5 - df.disturbance_0_5_absent
    df["fault"] = at_fault(df)
    return df.set_index(KEY)


def _boot(rng, n: int) -> np.ndarray:
    return rng.integers(0, n, size=(BOOT, n))


def compare(base: pd.DataFrame, cand: pd.DataFrame, rng) -> dict:
    both = base.index.intersection(cand.index)
    b, c = base.loc[both], cand.loc[both]
    rc = pd.DataFrame({"b": b.rc05, "c": c.rc05}).dropna()
    idx = _boot(rng, len(rc))
    bm, cm = rc.b.values[idx].mean(axis=1), rc.c.values[idx].mean(axis=1)
    lower, higher = int((rc.c < rc.b).sum()), int((rc.c > rc.b).sum())
    ok = (b.outcome == "success") & (c.outcome == "success")
    pb, pc = b.path_length_m[ok].values, c.path_length_m[ok].values
    pidx = _boot(rng, len(pb))
    ratio = pc[pidx].mean(axis=1) / pb[pidx].mean(axis=1)

    def rates(df):
        n = len(df)
        s, col = int((df.outcome == "success").sum()), int((df.outcome == "collision").sum())
        return dict(n=n, success=wilson(s, n), collision=wilson(col, n), at_fault=int(np.nansum(df.fault)))

    return dict(
        seeds=len(both), rc_seeds=len(rc),
        rc_base=(rc.b.mean(), *np.percentile(bm, [2.5, 97.5])),
        rc_cand=(rc.c.mean(), *np.percentile(cm, [2.5, 97.5])),
        rc_rel=((rc.c.mean() / rc.b.mean() - 1) * 100, *np.percentile((cm / bm - 1) * 100, [2.5, 97.5])),
        lower=lower, higher=higher, sign_p=sign_p(lower, higher),
        path_seeds=int(ok.sum()), path_ratio=(pc.mean() / pb.mean(), *np.percentile(ratio, [2.5, 97.5])),
        base=rates(b), cand=rates(c),
        success_only=(int(((c.outcome == "success") & (b.outcome != "success")).sum()),
                      int(((b.outcome == "success") & (c.outcome != "success")).sum())),
    )


def absent_check(base_dir: str, cand_dir: str) -> dict:
    """The robot-absent runs of both batches, per (scenario, seed) the candidate holds: the same walkers
    and cars at every step (largest position difference, m) and the same absent rows (agents, car time
    loss). The absent *disturbance* is measured at the places and times of each planner's robot, so it
    differs between planners by design; the runs themselves must not."""
    base, cand = Path(base_dir) / "trajectories", Path(cand_dir) / "trajectories"
    files, worst, shapes = 0, 0.0, True
    for f in sorted(cand.glob("*/_absent/*.parquet")):
        g = base / f.relative_to(cand)
        if not g.is_file():
            continue
        a, b = pd.read_parquet(f), pd.read_parquet(g)
        files += 1
        if len(a) != len(b):
            shapes = False
            continue
        num = [c for c in a.columns if c != "episode" and pd.api.types.is_numeric_dtype(a[c])]
        worst = max(worst, float(np.nanmax(np.abs(a[num].to_numpy(float) - b[num].to_numpy(float)), initial=0.0)))
    rows = []
    for d in (base_dir, cand_dir):
        df = pd.read_parquet(Path(d) / "baselines.parquet")
        rows.append(df.set_index(KEY)[["n_agents", "car_time_loss_s"]])
    both = rows[1].index.intersection(rows[0].index)
    row_diff = float((rows[0].loc[both] - rows[1].loc[both]).abs().max().max())
    return dict(trajectory_files=files, same_lengths=shapes, max_abs_diff=worst, rows=len(both),
                row_max_abs_diff=row_diff)


def by_scenario(base: pd.DataFrame, cand: pd.DataFrame, name: str, label: str) -> str:
    """One line per scenario: both sides' mean robot-caused disturbance and the seeds lower / higher."""
    both = base.index.intersection(cand.index)
    rc = pd.DataFrame({"b": base.loc[both].rc05, "c": cand.loc[both].rc05}).dropna()
    out = []
    for scen, g in rc.groupby(level="scenario"):
        out.append(f"  {scen}: `{name}` {g.b.mean():.3f}, {label} {g.c.mean():.3f} "
                   f"({int((g.c < g.b).sum())} lower / {int((g.c > g.b).sum())} higher, {len(g)} seeds)")
    return "\n".join(out)


def _ci(t, d=3, pct=False):
    f = "{:+.1f}" if pct else f"{{:.{d}f}}"
    return f"{f.format(t[0])} [{f.format(t[1])}, {f.format(t[2])}]"


def _rate(r):
    return f"{r[0] * 100:.0f} [{r[1] * 100:.0f}, {r[2] * 100:.0f}]"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("baseline")
    ap.add_argument("candidate")
    ap.add_argument("--candidate-planner", default="mcts-rnn-sef2")
    ap.add_argument("--against", default="mcts-rnn,mcts-rnn-sef2")
    ap.add_argument("--label", default=None)
    ap.add_argument("--by-scenario", action="store_true", help="also the robot-caused means per scenario")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    label = args.label or Path(args.candidate).name
    cand = load(args.candidate, args.candidate_planner)
    result = {"label": label, "absent": absent_check(args.baseline, args.candidate)}
    print("| candidate | against | seeds | robot-caused dist. against | candidate | change % | lower / higher (sign p) "
          "| path ratio (seeds) | success % cand / against | collisions (at fault) cand / against |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in args.against.split(","):
        r = compare(load(args.baseline, name), cand, rng)
        result[name] = r
        print(f"| {label} | `{name}` | {r['rc_seeds']} | {_ci(r['rc_base'])} | {_ci(r['rc_cand'])} | "
              f"{_ci(r['rc_rel'], pct=True)} | {r['lower']} / {r['higher']} ({r['sign_p']:.3f}) | "
              f"{_ci(r['path_ratio'])} ({r['path_seeds']}) | {_rate(r['cand']['success'])} / "
              f"{_rate(r['base']['success'])} | {round(r['cand']['collision'][0] * r['cand']['n'])} "
              f"({r['cand']['at_fault']}) / {round(r['base']['collision'][0] * r['base']['n'])} ({r['base']['at_fault']}) |")
        if args.by_scenario:
            print(by_scenario(load(args.baseline, name), cand, name, label))
    a = result["absent"]
    print(f"robot-absent runs: {a['trajectory_files']} trajectories in both, same lengths {a['same_lengths']}, largest "
          f"difference {a['max_abs_diff']:.2e}; {a['rows']} absent rows, largest difference {a['row_max_abs_diff']:.2e}")
    print("RESULT " + json.dumps(result, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
