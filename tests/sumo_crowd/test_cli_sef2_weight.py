"""`batch` / `simulate --sef2-accel-weight`: batch stores it in the manifest's planner options (the batch's identity) and
kept on --resume; the paper's default stays out of it; out of range exits 2 with one line."""

from sumo_crowd.cli import build_parser, main
from sumo_crowd.commands.batch import config_from_args


def test_batch_weight_is_recorded_and_kept_on_resume(tmp_path, monkeypatch):
    from sumo_crowd import batch

    base = ["batch", "--scenarios", "crosswalk", "--planners", "mcts-cv", "--out", str(tmp_path), "--iterations", "2"]
    cfg, _, _ = config_from_args(build_parser().parse_args([*base, "--sef2-accel-weight", "4"]))
    assert cfg.planner_options["sef2_accel_weight"] == 4.0
    plain, _, _ = config_from_args(build_parser().parse_args([*base, "--sef2-accel-weight", "1"]))
    assert "sef2_accel_weight" not in plain.planner_options
    monkeypatch.setattr(batch, "load_config", lambda out: cfg)  # the manifest of a started batch
    (tmp_path / "manifest.json").write_text("{}")
    resumed = build_parser().parse_args(["batch", "--out", str(tmp_path), "--resume", "--iterations", "3"])
    cfg2, _, _ = config_from_args(resumed)
    assert cfg2.planner_options["sef2_accel_weight"] == 4.0 and cfg2.planner_options["iterations"] == 3


def test_batch_weight_out_of_range_exits_2(tmp_path, capsys):
    assert main(["batch", "--out", str(tmp_path / "o"), "--sef2-accel-weight", "-1"]) == 2
    err = capsys.readouterr().err
    assert "--sef2-accel-weight" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_simulate_weight_reaches_the_planner_options(tmp_path, capsys):
    from sumo_crowd.commands.simulate import planner_options

    base = ["simulate", "--scenario", "crosswalk", "--planner", "mcts-rnn-sef2", "--out", str(tmp_path / "o")]
    assert planner_options(build_parser().parse_args([*base, "--sef2-accel-weight", "4"]))["sef2_accel_weight"] == 4.0
    assert "sef2_accel_weight" not in planner_options(build_parser().parse_args(base))
    assert main([*base, "--sef2-accel-weight", "2000"]) == 2
    err = capsys.readouterr().err
    assert "--sef2-accel-weight" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
