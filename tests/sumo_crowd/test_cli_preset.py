"""--preset of `simulate` and `batch`: the paper's configuration reaches the MCTS planners, is recorded
in a batch's manifest and survives --resume; the world planners ignore it."""

import pytest

from sumo_crowd.cli import build_parser, main
from sumo_crowd.commands.batch import config_from_args
from sumo_crowd.commands.simulate import planner_options
from sumo_crowd.planners import make_planner


def test_simulate_preset_becomes_a_planner_option():
    args = build_parser().parse_args(["simulate", "--scenario", "crosswalk", "--out", "x", "--preset", "paper"])
    assert planner_options(args)["preset"] == "paper"
    args = build_parser().parse_args(["simulate", "--scenario", "crosswalk", "--out", "x", "--preset", "default"])
    assert "preset" not in planner_options(args)


def test_bad_preset_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--scenario", "crosswalk", "--out", "x", "--preset", "fast"])
    assert exc.value.code == 2 and "fast" in capsys.readouterr().err


def test_paper_preset_builds_the_papers_planner_and_world_planners_ignore_it():
    paper = make_planner("mcts-cv", preset="paper", iterations=2)
    ours = make_planner("mcts-cv", iterations=2)
    assert not hasattr(paper, "fired") and hasattr(ours, "fired")  # no safety filter in the paper's planner
    assert paper.config.actions == "paper" and paper.config.ics is False and ours.config.ics is True
    assert paper.config.use_map is False and ours.config.use_map is True
    assert make_planner("straight", preset="paper") is not None
    assert make_planner("sumo-driver", preset="paper") is not None


def test_batch_preset_is_recorded_and_kept_on_resume(tmp_path, monkeypatch):
    from sumo_crowd import batch

    args = build_parser().parse_args(["batch", "--scenarios", "crosswalk", "--planners", "mcts-cv", "--out",
                                      str(tmp_path), "--preset", "paper", "--iterations", "2"])
    cfg, _, _ = config_from_args(args)
    assert cfg.planner_options["preset"] == "paper"
    monkeypatch.setattr(batch, "load_config", lambda out: cfg)
    (tmp_path / "manifest.json").write_text("{}")
    resumed = build_parser().parse_args(["batch", "--out", str(tmp_path), "--resume", "--iterations", "3"])
    cfg2, _, _ = config_from_args(resumed)
    assert cfg2.planner_options["preset"] == "paper" and cfg2.planner_options["iterations"] == 3


def test_batch_no_map_is_recorded_kept_on_resume_and_reaches_the_planner(tmp_path, monkeypatch):
    from sumo_crowd import batch

    args = build_parser().parse_args(["batch", "--scenarios", "crosswalk", "--planners", "mcts-cv", "--out",
                                      str(tmp_path), "--no-map", "--iterations", "2"])
    cfg, _, _ = config_from_args(args)
    assert cfg.planner_options["use_map"] is False
    assert make_planner("mcts-cv", **{k: v for k, v in cfg.planner_options.items()}).config.use_map is False
    plain, _, _ = config_from_args(build_parser().parse_args(["batch", "--scenarios", "crosswalk", "--planners",
                                                             "mcts-cv", "--out", str(tmp_path / "b")]))
    assert "use_map" not in plain.planner_options
    monkeypatch.setattr(batch, "load_config", lambda out: cfg)
    (tmp_path / "manifest.json").write_text("{}")
    resumed = build_parser().parse_args(["batch", "--out", str(tmp_path), "--resume"])
    assert config_from_args(resumed)[0].planner_options["use_map"] is False
