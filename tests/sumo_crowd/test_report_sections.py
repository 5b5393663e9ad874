"""The report's sections on a deterministic fake batch: pooled summary first, budgets on every table,
collision anatomy from recorded plans, the paper's results beside ours, and a real browser."""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd
import pytest

import batch_fakes as bf
from sumo_crowd.batch import BatchConfig, run_batch
from sumo_crowd.cli import main
from sumo_crowd.report import build_report
from sumo_crowd.report.stats import two_proportion_p, wilson

BUDGET = "budget: 7 search iterations per decision (MCTS planners)"


@pytest.fixture(scope="module")
def scripted(tmp_path_factory):
    out = tmp_path_factory.mktemp("scripted") / "res"
    cfg = BatchConfig(("scene",), ("plans", "quiet", "straight"), 1, seed=0, planner_options={"iterations": 7})
    run_batch(cfg, {"scene": {"name": "scene"}}, out, workers=1, episode_fn=bf.scripted_episode, progress=False)
    return out


@pytest.fixture(scope="module")
def built(scripted):
    ref = _csvs(scripted.parent / "crowdnav-results", {"sarl": ["Success"] * 3 + ["Timeout"]})
    assert main(["report", str(scripted), "--out", str(scripted.parent / "rep"), "--reference", str(ref)]) == 0
    return scripted.parent / "rep" / "report.md", scripted.parent / "rep" / "report.html"


def test_the_report_opens_with_one_row_per_planner_and_labels_every_table(built):
    md, _ = built
    text = md.read_text()
    order = [text.index(s) for s in ("## Summary", "outcomes.png", "## Beside the paper's results", "## Collisions",
                                     "## Per scenario", "## Figures")]
    assert order == sorted(order)
    summary = text[text.index("## Summary"):text.index("outcomes.png")]
    assert summary.count("\n| plans |") == 1 and "| scene |" not in summary  # pooled, one row each
    # every table with rows carries the budget in its caption
    captions = re.findall(r"\n\n([^\n]*)\n\n\| ", text)
    tables = [c for c in captions if "Episodes that erred" not in c and "Predictor metrics" not in c]
    assert len(tables) >= 6 and all(BUDGET in c for c in tables), tables
    assert "| sarl.csv | authors' per-episode CSV (ORCA) | 4 | 75.0 [" in text  # read from --reference
    # robot-at-fault: the fake planner drove into the standing pedestrian at 1 m/s
    row = next(line for line in summary.splitlines() if line.startswith("| plans |"))
    assert "| 1 (100.0%) [20.7, 100.0] |" in row


def test_collisions_section_explains_each_event(built):
    md, _ = built
    rep = md.parent
    text = md.read_text()
    sec = text[text.index("## Collisions"):text.index("## Per scenario")]
    assert "2 collision(s) and 2 near miss(es)" in sec  # plans and straight; quiet stopped at once
    lines = [line for line in sec.splitlines() if line.startswith("| ") and "scene / plans /" in line]
    assert len(lines) == 2
    hit, graze = (lines[0], lines[1]) if "| collision |" in lines[0] else (lines[1], lines[0])
    assert "pedestrian wall" in hit and "robot drove or turned into it" in hit and "1.00 / 0.00" in hit
    assert "yes, first by the decision at t=4.0 s (4 step(s) ahead)" in hit  # constant velocity saw it coming
    assert "pedestrian graze" in graze and "| 0.15 |" in graze and "| no |" in graze
    assert (rep / "collision_01.png").exists() and (rep / "near_miss_01.png").exists()
    # each of the 4 events as an animation, collisions first; the last 3 s (near misses: and 1 s after)
    from PIL import Image

    gifs = sorted(rep.glob("event_*.gif"))
    assert len(gifs) == 4 and sec.count("](event_0") == 4
    for g in gifs:
        with Image.open(g) as im:
            assert im.n_frames >= 5 and im.size[0] <= 400
    # the stopped robot was never near anyone; straight reported no plans
    assert "scene / quiet" not in sec
    assert all("not recorded" in line for line in sec.splitlines() if line.startswith("| ") and "scene / straight /" in line)


def _csvs(folder, rows: dict[str, list[str]]):
    folder.mkdir()
    head = "episode,num_agents,result,near_misses,closest_dist,path_length,path_time,%_disturbed,%_half_disturbed,%_quart_disturbed"
    for stem, results in rows.items():
        lines = [head] + [f"{i},4,{r},0,1.0,{10 + i},{12 + i},0.01,0.05,0.1" for i, r in enumerate(results)]
        (folder / f"{stem}.csv").write_text("\n".join(lines) + "\n")
    return folder


def test_reference_rows_counts_intervals_and_tests(tmp_path):
    from sumo_crowd.report.reference import comparison, load_csvs
    from sumo_crowd.report.render import to_markdown_text
    from sumo_crowd.report.sections import reference_blocks

    rng = np.random.default_rng(0)
    ep = pd.DataFrame({"planner": ["mcts-rnn"] * 20 + ["straight"] * 20, "scenario": "a",
                       "outcome": ["success"] * 17 + ["collision"] * 3 + ["success"] * 12 + ["collision"] * 8,
                       "path_length_m": rng.uniform(10, 20, 40), "disturbance_1": 0.02, "disturbance_0_5": 0.06,
                       "disturbance_0_25": 0.12})
    ref = _csvs(tmp_path / "crowdnav-results", {"mcts_rnn_sef1": ["Success"] * 8 + ["Collision"] * 2})
    side, tests = comparison(ep, ["mcts-rnn", "straight"], load_csvs(ref), "sumo scenarios")
    rows = side.set_index("planner / method")
    p, lo, hi = wilson(8, 10)
    assert rows.loc["mcts_rnn_sef1.csv", "success %"] == f"{100 * p:.1f} [{100 * lo:.1f}, {100 * hi:.1f}]"
    assert rows.loc["mcts_rnn_sef1.csv", "path m"].startswith("13.50 [")  # over the 8 successes: 10..17
    assert rows.loc["mcts_rnn_sef1.csv", "dist. >0.5 %"] == "5.00 [5.00, 5.00]"
    assert rows.loc["**mcts-rnn**", "success %"].startswith("85.0 [") and rows.loc["**mcts-rnn**", "n"] == 20
    assert rows.loc["**mcts-rnn**", "dist. >1 %"].startswith("2.00")
    assert rows.loc["MCTS-RNN SEF1", "success %"].startswith("98.2 [") and "**straight**" in rows.index
    assert list(side["planner / method"]).index("**straight**") > list(side["planner / method"]).index("mcts_rnn_sef1.csv")
    t = tests.set_index("planner").loc["mcts-rnn"]
    assert t["against"] == "mcts_rnn_sef1.csv" and t["success % ours / ref"] == "85.0 / 80.0"
    assert t["success p"] == f"{two_proportion_p(17, 20, 8, 10):.3f}"
    assert t["collision p"] == f"{two_proportion_p(3, 20, 2, 10):.3f}"
    md = to_markdown_text(reference_blocks(ep, ["mcts-rnn", "straight"], ref, "sumo scenarios", BUDGET), tmp_path)
    assert "a different testbed" in md and "Eiffert" in md and str(ref) in md and BUDGET in md
    # without CSVs: tested against the authors' re-run row (491 of 500)
    _, tests = comparison(ep, ["mcts-rnn"], None, "sumo scenarios")
    assert tests.iloc[0]["against"] == "re-run MCTS-RNN SEF1"
    assert tests.iloc[0]["success p"] in (f"{two_proportion_p(17, 20, 491, 500):.3f}", "< 0.001")


def test_two_proportion_test_by_hand():
    # 10/100 vs 2/500: pooled p = 12/600, z = (0.1 - 0.004) / sqrt(0.02 * 0.98 * (1/100 + 1/500))
    z = (0.1 - 0.004) / math.sqrt(0.02 * 0.98 * (0.01 + 0.002))
    assert two_proportion_p(10, 100, 2, 500) == pytest.approx(math.erfc(z / math.sqrt(2)))
    assert two_proportion_p(0, 100, 0, 500) == 1.0 and math.isnan(two_proportion_p(1, 0, 1, 5))
    assert two_proportion_p(50, 100, 250, 500) == pytest.approx(1.0)


def test_bad_reference_is_a_user_error(scripted, tmp_path, capsys):
    assert main(["report", str(scripted), "--out", str(tmp_path / "r"), "--reference", str(tmp_path / "nope")]) == 2
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["report", str(scripted), "--out", str(tmp_path / "r"), "--reference", str(empty)]) == 2
    err = capsys.readouterr().err
    assert "not a folder" in err and "holds none of" in err and "Traceback" not in err


def test_report_html_in_a_real_browser(built):
    from browser import check_page, find_browser

    if find_browser() is None:
        pytest.skip("no Chromium / Chrome installed (.ci/run installs Debian's chromium where apt is available)")
    _, page = built
    shot = page.parent / "report_screenshot.png"
    r = check_page(page, shot)
    assert r["errors"] == []
    n_png = len(list(page.parent.glob("*.png"))) - 1  # all but the screenshot
    n_gif = len(list(page.parent.glob("*.gif")))  # the events' and the sample episodes' animations
    assert n_gif >= 4 + 3 and len(r["images"]) == n_png + n_gif and n_png > 5
    assert all(i["complete"] and i["width"] > 0 for i in r["images"]), r["images"]
    assert sum("as it happened" in i["alt"] or "the whole episode" in i["alt"] for i in r["images"]) == n_gif
    assert shot.stat().st_size > 10_000 and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert r["height"] > 2000
