"""SARL rows beside the authors' published per-episode results, with 95 % confidence intervals.

    python reports/sarl_table.py BATCH_DIR [BATCH_DIR ...] [--authors sarl,sarl_cv] [--planners a,b]

Reads each batch's ``episodes.parquet`` (``sumo-crowd batch``) and the authors' CSVs
(``/work/shared/reference/crowdnav-results/<name>.csv``, 500 test episodes in their CrowdNav testbed),
maps the CSVs onto our episode columns (``result`` -> outcome, ``path_length``, ``path_time`` -> time to
goal, the three ``%_*disturbed`` shares) and prints one Markdown table (``sumo_crowd.report.tables``:
Wilson intervals for rates, t intervals for means; path and time over successful episodes). Rows of the
authors' CSVs are marked ``(authors)``. The authors' decision times were not logged per episode.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from sumo_crowd.report.tables import fmt_ci, group_stats, to_markdown

AUTHORS_DIR = Path("/work/shared/reference/crowdnav-results")
COLUMNS = (("success", "success %", 1), ("collision", "collision %", 1), ("timeout", "timeout %", 1),
           ("path_length_m", "path m", 2), ("time_to_goal_s", "time to goal s", 2), ("plan_ms_mean", "decision ms", 1),
           ("disturbance_1", "dist >1 %", 2), ("disturbance_0_5", "dist >0.5 %", 2), ("disturbance_0_25", "dist >0.25 %", 2))


def authors_episodes(name: str) -> pd.DataFrame:
    d = pd.read_csv(AUTHORS_DIR / f"{name}.csv")
    return pd.DataFrame({
        "planner": f"{name} (authors)", "outcome": d["result"].str.lower().replace({"reachgoal": "success"}),
        "path_length_m": d["path_length"], "time_to_goal_s": d["path_time"].where(d["result"] == "Success"),
        "plan_ms_mean": float("nan"), "disturbance_1": d["%_disturbed"], "disturbance_0_5": d["%_half_disturbed"],
        "disturbance_0_25": d["%_quart_disturbed"]})


def rows(episodes: pd.DataFrame, label: str) -> dict:
    s = group_stats(episodes)
    out = {"planner": label, "n": s["n"]}
    for key, title, digits in COLUMNS:
        scale = 100.0 if key.startswith("disturbance") else 1.0
        out[title] = fmt_ci(s[key] * scale, s[f"{key}_lo"] * scale, s[f"{key}_hi"] * scale, digits)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("batches", nargs="+")
    ap.add_argument("--authors", default="sarl,sarl_cv")
    ap.add_argument("--planners", help="comma-separated planner names to show (default: all but _absent)")
    args = ap.parse_args()
    table = []
    keep = args.planners.split(",") if args.planners else None
    for batch in args.batches:
        eps = pd.read_parquet(Path(batch) / "episodes.parquet")
        eps = eps[eps["planner"] != "_absent"]
        for name in keep or list(dict.fromkeys(eps["planner"])):
            g = eps[eps["planner"] == name]
            if len(g):
                table.append(rows(g, name))
    for name in filter(None, args.authors.split(",")):
        table.append(rows(authors_episodes(name), f"{name} (authors)"))
    print(to_markdown(pd.DataFrame(table)))


if __name__ == "__main__":
    main()
