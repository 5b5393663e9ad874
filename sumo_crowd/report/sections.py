"""Report sections as lists of blocks: the pooled summary, the comparison with the paper's results,
the collision anatomy and the per-scenario tables."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from sumo_crowd.report import plots
from sumo_crowd.report.events import WINDOW_S
from sumo_crowd.report.render import Animation, Heading, Image, Para, Table
from sumo_crowd.report.tables import OVERALL, display_tables, summary_tables

MAX_PICTURES = 12  # per kind (collisions, near misses)


def summary_blocks(t1: pd.DataFrame, planners, budget: str, out_dir: Path) -> list:
    """One row per planner (all scenarios pooled) and the outcome figure: what a reader wants first."""
    tabs = summary_tables(t1)
    blocks = [Heading("Summary: one row per planner, all scenarios pooled"),
              Table(tabs["outcomes"], f"**Outcomes; {budget}.** Mean [95% confidence interval]. Rates over the "
                    "episodes that did not err (Wilson interval); path length and time to goal over successful "
                    "episodes; planning time per decision averaged over episodes (Student t interval). "
                    "*Robot-at-fault collisions*: count (and % of episodes) of collisions in which the robot's own "
                    "motion (driving or turning) closed the gap to the agent faster than 0.2 m/s over the step into "
                    "contact."),
              Image(plots.outcome_bars(t1, planners, out_dir / "outcomes.png"),
                    "Success and collision rates per scenario and overall (95% Wilson intervals)."),
              Table(tabs["impact"], f"**The people around; {budget}.** Near misses: agent-steps with a clearance "
                    "under 0.2 m, per episode, and the share of episodes with any. *Humans' extra time / path*: per "
                    "pedestrian, against the same seed with the robot absent, the delay in reaching (within 0.5 m) "
                    "where it went without the robot and the extra distance walked (mean over pedestrians, then over "
                    "episodes; lower bounds for those still on their way when the episode ended). Disturbance, as the "
                    "paper defines it: share of agent-steps within 2 m of the robot with |acceleration| above 1, 0.5 "
                    "and 0.25 m/s², with the robot and, at the same places and times, in the run with it absent.")]
    if "straight" not in planners:
        blocks.append(Para("No `straight` row: add `straight` to `--planners` to see what each planner buys over "
                           "driving at the goal and ignoring everyone."))
    return blocks


def per_scenario_blocks(t1: pd.DataFrame, budget: str) -> list:
    shown = display_tables(t1)
    return [Heading("Per scenario"),
            Table(shown["outcomes"], f"**Outcomes per scenario; {budget}.** As in the summary; rows `{OVERALL}` "
                  "pool all scenarios."),
            Table(shown["disturbance"], f"**Disturbance and traffic per scenario; {budget}.** Share of agent-steps "
                  "within 2 m of the robot whose |acceleration| exceeds 1, 0.5 and 0.25 m/s²; *absent* is the same "
                  "measured around the robot's path in the run of the same seed with the robot absent. Car time "
                  "loss: summed SUMO time loss of the cars (– where there are none).")]


def reference_blocks(episodes: pd.DataFrame, planners, csv_dir, testbed: str, budget: str) -> list:
    from sumo_crowd.report import reference

    csvs = reference.load_csvs(csv_dir) if csv_dir else None
    side, tests = reference.comparison(episodes, planners, csvs, testbed)
    ref = reference.shipped()
    src = (f"the authors' per-episode CSVs read from `{csv_dir}`, " if csv_dir else "") + \
        "the paper's Table 1 and the authors' re-run (shipped with sumo-crowd)"
    blocks = [Heading("Beside the paper's results (a different testbed)"),
              Para(f"**Not the same experiment.** Reference rows come from {ref['testbed']}; ours from {testbed}. "
                   f"Sources: {src}. Citation: {ref['citation']}"),
              Table(side, f"**Ours beside the reference; {budget}.** Our rows pool all scenarios. Rates with 95% Wilson intervals (published rows: counts "
                    "taken as rate x 500). Path: ours and the CSVs over successful episodes, published rows over all "
                    "episodes. Disturbance in % of nearby agent-steps, mean over episodes.")]
    if not tests.empty:
        blocks.append(Table(tests, f"**Two-proportion tests; {budget}.** Two-sided pooled z-test of each difference, "
                            "our planner against its reference method (the CSV where given, else the re-run row)."))
    if not csv_dir:
        blocks.append(Para("Pass `--reference PATH` (the authors' `crowdnav-results` folder) for exact per-episode "
                           "counts and intervals of their methods."))
    return blocks


def collision_blocks(results_dir: Path, episodes: pd.DataFrame, out_dir: Path, budget: str,
                     animations=None) -> list:
    """The "Collisions" section: every collision and near miss in a table, pictures of the first ones,
    and an animation of each (collisions first) while ``animations`` (an
    :class:`~sumo_crowd.report.animations.Budget`; None: none) lasts."""
    from sumo_crowd.episode.decisions import read_decisions
    from sumo_crowd.report import anatomy, events
    from sumo_crowd.report.animations import event_animation

    found = events.batch_events(results_dir, episodes)
    n_col = sum(e.kind == "collision" for e in found)
    blocks = [Heading("Collisions"),
              Para(f"{n_col} collision(s) and {len(found) - n_col} near miss(es) (a run of steps with one agent "
                   "closer than 0.2 m). *Robot / it towards* split the closing speed along the line between the "
                   "two bodies over the step into the contact (near miss: into the 0.2 m zone); above 0.2 m/s counts "
                   "as moving in. *Executed plan predicted overlap*: whether one of the last 3 s of decisions "
                   "planned a step the robot then executed at which the predicted agent overlapped the planned "
                   "footprint (\"not recorded\": the planner did not report its plans).")]
    if not found:
        return blocks + [Para("No collision or near miss in this batch.")]
    pictures: dict[int, Path] = {}
    anims: dict[int, Path] = {}
    counts = {"collision": 0, "near miss": 0}

    def load(e):
        return (pd.read_parquet(e.files["tracks"]),
                read_decisions(e.files["decisions"]) if e.files.get("decisions") else None, _episode_row(episodes, e))

    for i, e in enumerate(found):
        if counts[e.kind] >= MAX_PICTURES:
            continue
        counts[e.kind] += 1
        tracks, decisions, row = load(e)
        shape = "disc" if str(row.get("robot_shape", "")) == "disc" else "rect"
        name = f"{e.kind.replace(' ', '_')}_{counts[e.kind]:02d}.png"
        pictures[i] = anatomy.draw_event(e, tracks, decisions, out_dir / name, shape=shape)
    if animations is not None:  # collisions first, then near misses, while the byte budget lasts
        for kind in ("collision", "near miss"):
            for i, e in enumerate(found):
                if e.kind == kind:
                    tracks, decisions, row = load(e)
                    gif = event_animation(e, tracks, decisions, row, out_dir / f"event_{i + 1:03d}.gif", animations)
                    if gif is not None:
                        anims[i] = gif
    table = events.events_table(found)
    table["picture"] = [pictures[i].stem if i in pictures else "–" for i in range(len(found))]
    if animations is not None:
        table["animation"] = [anims[i].stem if i in anims else "–" for i in range(len(found))]
    blocks.append(Table(table, f"**Every collision and near miss; {budget}.** Speeds in m/s over the step into it; "
                               "gaps in m."))
    if len(pictures) < len(found):
        blocks.append(Para(f"Pictures of the first {MAX_PICTURES} collisions and {MAX_PICTURES} near misses "
                           "(by scenario, planner and seed); the table lists all."))
    if animations is not None and len(anims) < len(found):
        blocks.append(Para(f"Animations of {len(anims)} of the {len(found)} events (collisions first): the report "
                           f"keeps its animations under {animations.limit / 1e6:.0f} MB together; `sumo-crowd render` "
                           "draws any episode."))
    for i in sorted(set(pictures) | set(anims)):
        e = found[i]
        caption = (f"#{i + 1} {e.kind}, {e.label}, {e.agent_kind} {e.agent_id}: {e.verdict} "
                   f"(robot {e.robot_part:+.2f} m/s towards it, it {e.agent_part:+.2f} m/s towards the "
                   f"robot); executed plan predicted overlap: {e.predicted}.")
        if i in pictures:
            blocks.append(Image(pictures[i], caption))
        if i in anims:
            blocks.append(Animation(anims[i], f"#{i + 1} {e.kind} as it happened: the last {WINDOW_S:g} s"
                                              + (" and 1 s after" if e.kind == "near miss" else "")
                                              + " (agent ringed; plan in force and predictions where recorded)."))
    return blocks


def _episode_row(episodes: pd.DataFrame, e) -> dict:
    sel = episodes[(episodes.scenario == e.scenario) & (episodes.planner == e.planner) & (episodes.seed == e.seed)]
    return sel.iloc[0].to_dict() if len(sel) else {"scenario": e.scenario, "planner": e.planner, "seed": e.seed}
