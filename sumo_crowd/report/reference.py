"""Our Table 1 beside the paper's results, which come from a different testbed (ORCA crowds).

Two kinds of reference numbers:

* shipped with the package (``eiffert2020_reference.json``, with its citation): the paper's Table 1
  and the authors' later re-run, 500 episodes each; counts for the intervals and tests are
  ``round(rate * 500)``;
* the authors' per-episode CSVs (``sumo-crowd report DIR --reference PATH``, a folder with
  ``mcts_rnn_sef1.csv``, ``mcts_cv.csv``, ``potential_field.csv``, ``sarl.csv``, ``sarl_cv.csv``; they
  are read from there, never copied), from which every rate gets an exact count.

Every rate carries a 95% Wilson interval; each of our planners' success and collision rates is
compared with its reference method by a two-sided pooled two-proportion z-test: against the CSV
where there is one, otherwise against the re-run row. Path length is over successful episodes for
our rows and the CSVs, over all episodes in the published rows (as published). Disturbance is the
per-episode share of nearby agent-steps with |acceleration| above 1 / 0.5 / 0.25 m/s², averaged over
episodes, in %.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from sumo_crowd.errors import UserError
from sumo_crowd.report.stats import mean_ci, two_proportion_p, wilson
from sumo_crowd.report.tables import fmt_ci

DATA_FILE = Path(__file__).resolve().parent / "eiffert2020_reference.json"
CSV_OF = {"mcts-rnn": "mcts_rnn_sef1", "mcts-cv": "mcts_cv", "potential-field": "potential_field",
          "sarl": "sarl", "sarl-cv": "sarl_cv"}
CSV_COLUMNS = ("result", "near_misses", "path_length", "path_time", "%_disturbed", "%_half_disturbed",
               "%_quart_disturbed")
DISTURBANCE = (("disturbance_1", "%_disturbed"), ("disturbance_0_5", "%_half_disturbed"),
               ("disturbance_0_25", "%_quart_disturbed"))


def shipped() -> dict:
    """The shipped reference rows with their citation (paper Table 1, authors' re-run)."""
    return json.loads(DATA_FILE.read_text(encoding="utf-8"))


def load_csvs(folder: str | Path) -> dict[str, pd.DataFrame]:
    """The authors' per-episode CSVs found in ``folder``, by file stem; UserError when there are none
    or one lacks a column."""
    folder = Path(folder)
    if not folder.is_dir():
        raise UserError(f"--reference {folder} is not a folder (the authors' crowdnav-results CSVs)")
    out = {}
    for stem in CSV_OF.values():
        f = folder / f"{stem}.csv"
        if not f.exists():
            continue
        try:
            df = pd.read_csv(f)
        except Exception as exc:  # noqa: BLE001 - a damaged CSV is the user's file: say which
            raise UserError(f"--reference: cannot read {f}: {exc}") from None
        missing = [c for c in CSV_COLUMNS if c not in df]
        if missing:
            raise UserError(f"--reference: {f} lacks column(s) {', '.join(missing)}")
        out[stem] = df
    if not out:
        raise UserError(f"--reference {folder} holds none of {', '.join(f'{s}.csv' for s in CSV_OF.values())}")
    return out


def _rate_cell(k: int, n: int) -> str:
    p, lo, hi = wilson(int(k), int(n))
    return fmt_ci(100 * p, 100 * lo, 100 * hi)


def _mean_cell(values, scale: float = 1.0, digits: int = 2) -> str:
    m, lo, hi, _ = mean_ci(np.asarray(values, dtype=float) * scale)
    return fmt_ci(m, max(lo, 0.0) if np.isfinite(lo) else lo, hi, digits)


def _fmt_p(p: float) -> str:
    if not np.isfinite(p):
        return "–"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def _csv_counts(df: pd.DataFrame) -> dict:
    r = df["result"].astype(str).str.lower()
    return {"n": len(df), "success": int((r == "success").sum()), "collision": int((r == "collision").sum())}


def _ours(episodes: pd.DataFrame, planner: str) -> dict:
    g = episodes[(episodes["planner"] == planner) & (episodes["outcome"] != "error")]
    return {"n": len(g), "success": int((g["outcome"] == "success").sum()),
            "collision": int((g["outcome"] == "collision").sum()), "episodes": g}


def comparison(episodes: pd.DataFrame, planners, csvs: dict[str, pd.DataFrame] | None,
               testbed: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(side-by-side table, tests table). Our pooled rows (all scenarios) and, under each, its
    reference rows; reference methods none of our planners match come last."""
    ref = shipped()
    labels = {k: v["label"] for k, v in ref["sources"].items()}
    csvs = csvs or {}
    rows, tests = [], []
    ours_ref = [p for p in planners] + [r["planner"] for r in ref["rows"] if r["planner"] not in planners]
    for p in dict.fromkeys(ours_ref):
        mine = _ours(episodes, p) if p in planners else None
        if mine is not None and mine["n"]:
            g = mine["episodes"]
            ok = g[g["outcome"] == "success"]
            row = {"planner / method": f"**{p}**", "testbed": f"**ours: {testbed}**", "n": mine["n"],
                   "success %": _rate_cell(mine["success"], mine["n"]),
                   "collision %": _rate_cell(mine["collision"], mine["n"]),
                   "path m": _mean_cell(ok["path_length_m"] if "path_length_m" in ok else [], digits=2)}
            for key, _ in DISTURBANCE:
                row[f"dist. >{key.split('_', 1)[1].replace('_', '.')} %"] = _mean_cell(
                    g[key] if key in g else [], scale=100.0)
            rows.append(row)
        for r in (x for x in ref["rows"] if x["planner"] == p):
            k_s, k_c = round(r["success"] * 5), round(r["collision"] * 5)  # of 500 episodes
            row = {"planner / method": r["method"], "testbed": f"{labels[r['source']]} (ORCA)", "n": 500,
                   "success %": _rate_cell(k_s, 500), "collision %": _rate_cell(k_c, 500),
                   "path m": f"{r['path_m']:.2f} (all episodes)"}
            for key, _ in DISTURBANCE:
                row[f"dist. >{key.split('_', 1)[1].replace('_', '.')} %"] = f"{r[key]:.2f}"
            rows.append(row)
        stem = CSV_OF.get(p)
        if stem in csvs:
            df = csvs[stem]
            c = _csv_counts(df)
            ok = df[df["result"].astype(str).str.lower() == "success"]
            row = {"planner / method": f"{stem}.csv", "testbed": "authors' per-episode CSV (ORCA)", "n": c["n"],
                   "success %": _rate_cell(c["success"], c["n"]), "collision %": _rate_cell(c["collision"], c["n"]),
                   "path m": _mean_cell(ok["path_length"], digits=2)}
            for key, col in DISTURBANCE:
                row[f"dist. >{key.split('_', 1)[1].replace('_', '.')} %"] = _mean_cell(df[col], scale=100.0)
            rows.append(row)
        if mine is not None and mine["n"]:
            against = None
            if stem in csvs:
                c = _csv_counts(csvs[stem])
                against = (f"{stem}.csv", c["n"], c["success"], c["collision"])
            else:
                rerun = [x for x in ref["rows"] if x["planner"] == p and x["source"] == "rerun"]
                if rerun:
                    x = rerun[0]
                    against = (f"re-run {x['method']}", 500, round(x["success"] * 5), round(x["collision"] * 5))
            if against is not None:
                name, n, ks, kc = against
                tests.append({"planner": p, "against": name,
                              "success % ours / ref": f"{100 * mine['success'] / mine['n']:.1f} / {100 * ks / n:.1f}",
                              "success p": _fmt_p(two_proportion_p(mine["success"], mine["n"], ks, n)),
                              "collision % ours / ref": f"{100 * mine['collision'] / mine['n']:.1f} / {100 * kc / n:.1f}",
                              "collision p": _fmt_p(two_proportion_p(mine["collision"], mine["n"], kc, n))})
    return pd.DataFrame(rows), pd.DataFrame(tests)


def planners_with_reference(planners) -> list[str]:
    names = {r["planner"] for r in shipped()["rows"]}
    return [p for p in planners if p in names]

