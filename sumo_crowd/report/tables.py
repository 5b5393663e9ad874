"""Table 1 of a batch: per scenario x planner and overall per planner, with 95% confidence intervals.

Rates (success, collision, timeout, robot-at-fault collisions, episodes with a near miss) are over
the episodes that did not err, with Wilson score intervals. Path length and time to goal are over
successful episodes; planning time, near misses, the humans' extra path and time, disturbance and
car time loss over the episodes where they are defined; means carry Student-t intervals.

A *robot-at-fault* collision is one where the robot's body point nearest the agent moved towards it
(driving or turning) faster than :data:`sumo_crowd.episode.contact.AT_FAULT_MPS` (0.2 m/s) over the
step into contact
(``collision_approach_mps``; batches older than that column show "–").
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from sumo_crowd.episode.contact import AT_FAULT_MPS
from sumo_crowd.report.stats import Z95, mean_ci, t_quantile, two_proportion_p, wilson  # noqa: F401 - re-exported

RATES = (("success", "success %"), ("collision", "collision %"), ("timeout", "timeout %"))
EXTRA_RATES = (("at_fault", "robot-at-fault collisions %"), ("near_miss_ep", "episodes with a near miss %"))
MEANS = (
    # column, label, which episodes
    ("path_length_m", "path length m", "success"),
    ("time_to_goal_s", "time to goal s", "success"),
    ("plan_ms_mean", "planning ms (mean)", "valid"),
    ("plan_ms_p95", "planning ms (p95)", "valid"),
    ("nodes_per_decision", "nodes / decision", "valid"),
    ("near_misses", "near misses / episode", "valid"),
    ("agent_extra_time_s", "humans' extra time s", "valid"),
    ("agent_extra_path_m", "humans' extra path m", "valid"),
    ("safety_interventions", "safety interventions / episode", "valid"),
    ("disturbance_1", "dist. >1 robot", "valid"),
    ("disturbance_1_absent", "dist. >1 absent", "valid"),
    ("disturbance_0_5", "dist. >0.5 robot", "valid"),
    ("disturbance_0_5_absent", "dist. >0.5 absent", "valid"),
    ("disturbance_0_25", "dist. >0.25 robot", "valid"),
    ("disturbance_0_25_absent", "dist. >0.25 absent", "valid"),
    ("car_time_loss_s", "car time loss s", "valid"),
    ("car_time_loss_s_absent", "car time loss absent s", "valid"),
)
OVERALL = "overall"
SIGNED = ("agent_extra_time_s", "agent_extra_path_m")  # may be negative: no clipping at 0


def at_fault(episodes: pd.DataFrame) -> pd.Series:
    """Per episode: a collision in which the robot drove or turned into the agent faster than 0.2 m/s (NaN where
    the batch predates ``collision_approach_mps``)."""
    approach = episodes["collision_approach_mps"] if "collision_approach_mps" in episodes else pd.Series(
        np.nan, index=episodes.index)
    hit = episodes["outcome"] == "collision"
    out = pd.Series(0.0, index=episodes.index)
    out[hit & (approach > AT_FAULT_MPS)] = 1.0
    out[hit & approach.isna()] = np.nan
    return out


def group_stats(g: pd.DataFrame) -> dict:
    """Numbers of one table row: ``<name>``, ``<name>_lo``, ``<name>_hi`` (rates in %), ``n``, ``n_error``;
    rates also ``<name>_k`` (episodes counted)."""
    valid = g[g["outcome"] != "error"]
    success = valid[valid["outcome"] == "success"]
    out = {"n": int(len(g)), "n_error": int((g["outcome"] == "error").sum()), "n_valid": int(len(valid))}

    def rate(name, k, n):
        p, lo, hi = wilson(int(k), int(n))
        out[name], out[f"{name}_lo"], out[f"{name}_hi"], out[f"{name}_k"] = 100 * p, 100 * lo, 100 * hi, int(k)

    for outcome, _ in RATES:
        rate(outcome, (valid["outcome"] == outcome).sum(), len(valid))
    fault = at_fault(valid)
    if fault.isna().any():
        out.update(at_fault=np.nan, at_fault_lo=np.nan, at_fault_hi=np.nan, at_fault_k=-1)
    else:
        rate("at_fault", fault.sum(), len(valid))
    near = pd.to_numeric(valid["near_misses"], errors="coerce") if "near_misses" in valid else pd.Series(dtype=float)
    rate("near_miss_ep", (near > 0).sum(), near.notna().sum())
    for col, _, which in MEANS:
        src = success if which == "success" else valid
        vals = pd.to_numeric(src[col], errors="coerce") if col in src else []
        m, lo, hi, n = mean_ci(vals)
        # clip the interval to the quantity's range: shares in [0, 1], the rest non-negative
        if col not in SIGNED:
            lo = max(lo, 0.0) if np.isfinite(lo) else lo
        if col.startswith("disturbance") and np.isfinite(hi):
            hi = min(hi, 1.0)
        out[col], out[f"{col}_lo"], out[f"{col}_hi"], out[f"{col}_n"] = m, lo, hi, n
    return out


def table1(episodes: pd.DataFrame, planners_order=None) -> pd.DataFrame:
    """One row per (scenario, planner) and one per planner over all scenarios (scenario = "overall")."""
    rows = []
    order = list(planners_order or dict.fromkeys(episodes["planner"]))
    scenarios = list(dict.fromkeys(episodes["scenario"]))
    for scen in scenarios + [OVERALL]:
        sub = episodes if scen == OVERALL else episodes[episodes["scenario"] == scen]
        for planner in order:
            g = sub[sub["planner"] == planner]
            if len(g):
                rows.append({"scenario": scen, "planner": planner, **group_stats(g)})
    return pd.DataFrame(rows)


def fmt_ci(m: float, lo: float, hi: float, digits: int = 1) -> str:
    if not np.isfinite(m):
        return "–"
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def fmt_rate_k(r: pd.Series, key: str) -> str:
    """``k (p%) [lo, hi]`` for a counted rate (interval of the rate, in %)."""
    if not np.isfinite(r[key]):
        return "–"
    return f"{int(r[f'{key}_k'])} ({r[key]:.1f}%) [{r[f'{key}_lo']:.1f}, {r[f'{key}_hi']:.1f}]"


def _digits(col: str) -> int:
    if col == "nodes_per_decision":
        return 0
    return 3 if col.startswith("disturbance") else (2 if col.startswith("agent_extra") else 1)


def _cells(t1: pd.DataFrame, col: str) -> list[str]:
    return [fmt_ci(*r, digits=_digits(col)) for r in t1[[col, f"{col}_lo", f"{col}_hi"]].to_numpy()]


def _n_err(t1: pd.DataFrame) -> list[str]:
    return [f"{n} ({e})" if e else f"{n}" for n, e in zip(t1["n"], t1["n_error"])]


def summary_tables(t1: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """The tables a reader wants first, one row per planner (all scenarios pooled): "outcomes"
    (rates, robot-at-fault collisions, efficiency, planning) and "impact" (on the people around)."""
    o = t1[t1["scenario"] == OVERALL].reset_index(drop=True)
    if o.empty:
        return {"outcomes": pd.DataFrame(), "impact": pd.DataFrame()}
    a = pd.DataFrame({"planner": o["planner"], "n (err)": _n_err(o)})
    for key, label in RATES:
        a[label] = _cells(o, key)
    a["robot-at-fault collisions"] = [fmt_rate_k(r, "at_fault") for _, r in o.iterrows()]
    for col in ("path_length_m", "time_to_goal_s", "plan_ms_mean", "nodes_per_decision", "safety_interventions"):
        a[dict((c, lbl) for c, lbl, _ in MEANS)[col]] = _cells(o, col)
    if (o["safety_interventions_n"] == 0).all():
        a = a.drop(columns=["safety interventions / episode"])
    b = pd.DataFrame({"planner": a["planner"]})
    b["near misses / episode"] = _cells(o, "near_misses")
    b["episodes with a near miss %"] = _cells(o, "near_miss_ep")
    for col in ("agent_extra_time_s", "agent_extra_path_m", "disturbance_1", "disturbance_1_absent", "disturbance_0_5",
                "disturbance_0_5_absent", "disturbance_0_25", "disturbance_0_25_absent"):
        b[dict((c, lbl) for c, lbl, _ in MEANS)[col]] = _cells(o, col)
    return {"outcomes": a, "impact": b}


def display_tables(t1: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """Per-scenario tables: "outcomes" (rates, path, time, planning) and "disturbance" (with/without
    robot, cars)."""
    if t1.empty:
        return {"outcomes": pd.DataFrame(), "disturbance": pd.DataFrame()}
    a = pd.DataFrame({"scenario": t1["scenario"], "planner": t1["planner"], "n (err)": _n_err(t1)})
    for key, label in RATES:
        a[label] = _cells(t1, key)
    a["robot-at-fault collisions"] = [fmt_rate_k(r, "at_fault") for _, r in t1.iterrows()]
    b = a[["scenario", "planner"]].copy()
    for col, label, _ in MEANS:
        if col in ("safety_interventions", "agent_extra_time_s", "agent_extra_path_m", "near_misses"):
            continue
        target = a if not (col.startswith("disturbance") or col.startswith("car_")) else b
        target[label] = _cells(t1, col)
    return {"outcomes": a, "disturbance": b}


def budget_label(manifest: dict) -> str:
    """The search budget of a batch as its tables' label, from the manifest's ``planner_options``."""
    opts = (manifest.get("config") or {}).get("planner_options") or {}
    if opts.get("iterations") is not None:
        text = f"budget: {int(opts['iterations'])} search iterations per decision (MCTS planners)"
    elif opts.get("budget_ms") is not None:
        text = f"budget: {float(opts['budget_ms']):g} ms per decision (MCTS planners, wall clock)"
    else:
        text = "budget: the planners' defaults"
    extra = {k: v for k, v in opts.items() if k not in ("iterations", "budget_ms", "checkpoint_sha256")}
    return text + (f"; options {json.dumps(extra)}" if extra else "")


def to_markdown(df: pd.DataFrame) -> str:
    """A GitHub-flavoured Markdown table (no extra dependency)."""
    if df.empty:
        return "_no rows_"
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(str(v).replace("|", "\\|") for v in row) + " |")
    return "\n".join(lines)
