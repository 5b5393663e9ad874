"""Collisions and near misses of a batch, one :class:`Event` each, with what explains them.

* A *collision* is the contact that ended an episode: the agent nearest the robot at its last step.
* A *near miss* is a run of consecutive steps in which one agent's clearance stays in (0, 0.2) m;
  the event is at the run's smallest clearance. The steps that lead straight into a collision with
  the same agent belong to that collision, not to a near miss.

For each event (:mod:`sumo_crowd.episode.contact`): both speeds and the closing-speed split over the step
into the contact (for a near miss: the step into the near-miss zone), and a verdict on who moved
into whom (a part above :data:`~sumo_crowd.episode.contact.AT_FAULT_MPS` counts as moving in).

*Did the executed plan predict it?* When the episode's ``decisions.parquet`` exists: for each
decision of the last :data:`WINDOW_S` seconds before the event, every plan step ``h`` the robot then
executed (the first always; a later one while the robot's actual positions stayed within
:data:`EXECUTED_TOL` of that plan), up to the event's step, gets the gap between the planned robot
footprint and the predicted mean position of that agent. The answer is "yes" when any such gap was
below 0 (the planner expected the overlap and drove on; the first decision that did is named), else
"no"; either way with the smallest such gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from planner.tracks import ROBOT_ID
from sumo_crowd.episode.contact import AT_FAULT_MPS, RECT, encounter, robot_clearances, step_clearances
from sumo_crowd.episode.metrics import agent_clearances
from sumo_crowd.episode.collisions import NEAR_MISS

WINDOW_S = 3.0
EXECUTED_TOL = 0.1  # m: a plan step counts as executed while the robot stayed this close to the plan


@dataclass
class Event:
    scenario: str
    planner: str
    seed: int
    kind: str  # "collision" | "near miss"
    step: int
    t: float
    agent_id: str
    agent_kind: str
    clearance: float
    robot_speed: float
    agent_speed: float
    robot_part: float
    agent_part: float
    verdict: str
    predicted: str  # "yes ...", "no ...", "not predicted", "not recorded"
    predicted_gap: float = math.nan  # smallest predicted gap at an executed plan step (m)
    start_step: int = -1  # first step of a near-miss run (= step for a collision)
    files: dict = field(default_factory=dict)  # "tracks", "decisions" paths

    @property
    def label(self) -> str:
        return f"{self.scenario} / {self.planner} / seed {self.seed} / t={self.t:.1f} s"


def verdict(robot_part: float, agent_part: float) -> str:
    if not (np.isfinite(robot_part) and np.isfinite(agent_part)):
        return "–"
    robot_in, agent_in = robot_part > AT_FAULT_MPS, agent_part > AT_FAULT_MPS
    if robot_in and agent_in:
        return "both moved in"
    if robot_in:
        return "robot drove or turned into it"
    if agent_in:
        return "it moved into the robot"
    return "neither closing fast"


def _robot_shape(row: dict) -> str:
    return "disc" if str(row.get("robot_shape") or "") == "disc" else RECT


def near_miss_runs(tracks: pd.DataFrame, shape: str = RECT, exclude: tuple[str, int] | None = None):
    """[(agent_id, first_step, min_step, min_clearance)] of near-miss runs, by first step; ``exclude``
    = (agent, contact step) drops the run that leads into that contact."""
    agents = tracks[tracks["agent_id"] != ROBOT_ID]
    robot = tracks[tracks["agent_id"] == ROBOT_ID].sort_values("step")
    c = agent_clearances(agents, robot, shape)
    near = agents.assign(c=c)[(c > 0.0) & (c < NEAR_MISS)]
    runs = []
    for aid, g in near.groupby("agent_id", sort=False):
        g = g.sort_values("step")
        bounds = [0, *(np.flatnonzero(np.diff(g["step"].to_numpy()) != 1) + 1), len(g)]
        for a, b in zip(bounds[:-1], bounds[1:]):
            part = g.iloc[a:b]
            first, last = int(part["step"].iloc[0]), int(part["step"].iloc[-1])
            if exclude is not None and str(aid) == exclude[0] and last >= exclude[1] - 1:
                continue
            i = int(np.argmin(part["c"].to_numpy()))
            runs.append((str(aid), first, int(part["step"].iloc[i]), float(part["c"].iloc[i])))
    return sorted(runs, key=lambda r: r[1])


def plan_gaps(decisions: pd.DataFrame, tracks: pd.DataFrame, agent_id: str, step: int, shape: str = RECT,
              window_s: float = WINDOW_S) -> pd.DataFrame:
    """Predicted gaps to ``agent_id`` at the executed plan steps of the decisions in the window before
    ``step``: columns ``decision, h, at_step, gap``."""
    cols = ["decision", "h", "at_step", "gap"]
    robot = tracks[tracks["agent_id"] == ROBOT_ID].set_index("step").sort_index()
    agent = tracks[tracks["agent_id"] == agent_id].set_index("step").sort_index()
    if decisions is None or decisions.empty or step not in robot.index or agent.empty:
        return pd.DataFrame(columns=cols)
    t_event = float(robot.loc[step, "t"])
    dec = decisions[(decisions["t"] >= t_event - window_s - 1e-6) & (decisions["step"] < step)]
    length, width = float(robot["length"].iloc[0]), float(robot["width"].iloc[0])
    kind = 1 if str(agent["kind"].iloc[0]) == "vehicle" else 0
    size = agent[["length", "width"]].iloc[0].to_numpy(float)
    out = []
    for d, g in dec.groupby("step"):
        plan = g[g["agent_id"] == ROBOT_ID].set_index("h").sort_index()
        pred = g[g["agent_id"] == agent_id].set_index("h").sort_index()
        heading = float(agent.loc[d, "heading"]) if d in agent.index else float(agent["heading"].iloc[0])
        for h in pred.index:
            at = int(d) + int(h)
            if h not in plan.index or at > step or at not in robot.index:
                continue
            if h > 1:  # executed only while the robot kept to this plan
                steps = range(int(d) + 1, at + 1)
                if any(s not in robot.index or h_ not in plan.index or
                       math.hypot(robot.loc[s, "x"] - plan.loc[h_, "x"], robot.loc[s, "y"] - plan.loc[h_, "y"]) > EXECUTED_TOL
                       for h_, s in zip(range(1, int(h) + 1), steps)):
                    break
            pose = np.array([plan.loc[h, "x"], plan.loc[h, "y"], plan.loc[h, "heading"], 0.0], dtype=float)
            gap = robot_clearances(pose, shape, length, width, np.array([kind]),
                                   pred.loc[[h], ["x", "y"]].to_numpy(float), np.array([heading]), size[None])[0]
            out.append((int(d), int(h), at, float(gap)))
    return pd.DataFrame(out, columns=cols)


def _predicted(decisions, tracks, agent_id, step, shape) -> tuple[str, float]:
    if decisions is None:
        return "not recorded", math.nan
    gaps = plan_gaps(decisions, tracks, agent_id, step, shape)
    if gaps.empty:
        return "not predicted", math.nan
    smallest = float(gaps["gap"].min())
    overlap = gaps[gaps["gap"] < 0].sort_values(["decision", "h"])
    if overlap.empty:
        return "no", smallest
    first = overlap.iloc[0]
    t = float(decisions.loc[decisions["step"] == first["decision"], "t"].iloc[0])
    return f"yes, first by the decision at t={t:.1f} s ({int(first['h'])} step(s) ahead)", smallest


def episode_events(row: dict, tracks: pd.DataFrame, decisions: pd.DataFrame | None) -> list[Event]:
    """The collision (if the episode ended in one) and the near misses of one episode."""
    shape = _robot_shape(row)
    base = dict(scenario=str(row["scenario"]), planner=str(row["planner"]), seed=int(row["seed"]))
    robot_steps = tracks.loc[tracks["agent_id"] == ROBOT_ID, "step"]
    if robot_steps.empty:
        return []
    t_of = tracks.drop_duplicates("step").set_index("step")["t"]
    events, exclude = [], None
    if row.get("outcome") == "collision":
        last = int(robot_steps.max())
        c = step_clearances(tracks, last, shape)
        if not c.empty:
            aid = str(c.idxmin())
            e = encounter(tracks, aid, last, shape)
            pred, gap = _predicted(decisions, tracks, aid, last, shape)
            events.append(Event(**base, kind="collision", step=last, t=float(t_of[last]), agent_id=aid,
                                agent_kind=e["kind"], clearance=float(c.min()), robot_speed=e["robot_speed"],
                                agent_speed=e["agent_speed"], robot_part=e["robot_part"], agent_part=e["agent_part"],
                                verdict=verdict(e["robot_part"], e["agent_part"]), predicted=pred, predicted_gap=gap,
                                start_step=last))
            exclude = (aid, last)
    for aid, first, at, clearance in near_miss_runs(tracks, shape, exclude):
        e = encounter(tracks, aid, first, shape)
        pred, gap = _predicted(decisions, tracks, aid, at, shape)
        events.append(Event(**base, kind="near miss", step=at, t=float(t_of[at]), agent_id=aid, agent_kind=e["kind"],
                            clearance=clearance, robot_speed=e["robot_speed"], agent_speed=e["agent_speed"],
                            robot_part=e["robot_part"], agent_part=e["agent_part"],
                            verdict=verdict(e["robot_part"], e["agent_part"]), predicted=pred, predicted_gap=gap,
                            start_step=first))
    return events


def batch_events(results_dir: Path, episodes: pd.DataFrame) -> list[Event]:
    """Every collision and near miss of a batch, ordered by scenario, planner, seed and time. Only
    episodes whose row shows a collision or a near miss are read."""
    from sumo_crowd.episode.decisions import read_decisions
    from sumo_crowd.fileio import parquet_problem

    results_dir = Path(results_dir)
    sel = episodes[(episodes["outcome"] == "collision") | (pd.to_numeric(episodes["near_misses"], errors="coerce") > 0)]
    order = {s: i for i, s in enumerate(dict.fromkeys(episodes["scenario"]))}
    porder = {p: i for i, p in enumerate(dict.fromkeys(episodes["planner"]))}
    sel = sel.assign(_s=sel["scenario"].map(order), _p=sel["planner"].map(porder)).sort_values(["_s", "_p", "seed"])
    out = []
    for row in sel.to_dict("records"):
        rel = Path(str(row["scenario"])) / str(row["planner"]) / f"seed-{int(row['seed'])}"
        tpath = results_dir / "trajectories" / rel.with_suffix(".parquet")
        dpath = results_dir / "trajectories" / rel.with_suffix(".decisions.parquet")
        if not tpath.exists() or parquet_problem(tpath):  # a damaged one is named by the report's notes
            continue
        tracks = pd.read_parquet(tpath)
        readable = dpath.exists() and not parquet_problem(dpath)  # a damaged one is named by the report's notes
        decisions = read_decisions(dpath) if readable else None
        for e in episode_events(row, tracks, decisions):
            e.files = {"tracks": tpath, "decisions": dpath if readable else None}
            out.append(e)
    return out


def events_table(events: list[Event]) -> pd.DataFrame:
    """All events as a display table (speeds in m/s, gaps in m)."""

    def f(v, d=2):
        return f"{v:.{d}f}" if np.isfinite(v) else "–"

    return pd.DataFrame([{
        "#": i + 1, "what": e.kind, "episode": f"{e.scenario} / {e.planner} / seed {e.seed}", "t s": f"{e.t:.1f}",
        "agent": f"{e.agent_kind} {e.agent_id}", "clearance m": f(e.clearance),
        "speed robot / agent m/s": f"{f(e.robot_speed)} / {f(e.agent_speed)}",
        "towards the other: robot / agent m/s": f"{f(e.robot_part)} / {f(e.agent_part)}",
        "who moved in": e.verdict, "executed plan predicted overlap": e.predicted,
        "smallest planned gap m": f(e.predicted_gap)} for i, e in enumerate(events)])
