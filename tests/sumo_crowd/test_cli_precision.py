"""--precision of `simulate` and `batch` reaches the planner options (and survives a batch --resume)."""

import pytest

from sumo_crowd.cli import build_parser, main
from sumo_crowd.commands.batch import config_from_args
from sumo_crowd.commands.simulate import planner_options


def test_simulate_precision_becomes_a_planner_option():
    args = build_parser().parse_args(["simulate", "--scenario", "crosswalk", "--out", "x", "--precision", "float32"])
    assert planner_options(args)["precision"] == "float32"
    args = build_parser().parse_args(["simulate", "--scenario", "crosswalk", "--out", "x"])
    assert "precision" not in planner_options(args)


def test_bad_precision_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--scenario", "crosswalk", "--out", "x", "--precision", "fp16"])
    assert exc.value.code == 2 and "fp16" in capsys.readouterr().err


def test_batch_precision_is_recorded_and_kept_on_resume(tmp_path, monkeypatch):
    from sumo_crowd import batch

    args = build_parser().parse_args(["batch", "--scenarios", "crosswalk", "--planners", "mcts-cv", "--out",
                                      str(tmp_path), "--precision", "bfloat16", "--iterations", "2"])
    cfg, _, _ = config_from_args(args)
    assert cfg.planner_options["precision"] == "bfloat16"
    monkeypatch.setattr(batch, "load_config", lambda out: cfg)  # the manifest of a started batch
    (tmp_path / "manifest.json").write_text("{}")
    resumed = build_parser().parse_args(["batch", "--out", str(tmp_path), "--resume", "--iterations", "3"])
    cfg2, _, _ = config_from_args(resumed)
    assert cfg2.planner_options["precision"] == "bfloat16" and cfg2.planner_options["iterations"] == 3
