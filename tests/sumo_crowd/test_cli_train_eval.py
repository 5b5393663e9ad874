"""Tiny end-to-end runs of `sumo-crowd train` and `sumo-crowd evaluate-predictor` (seconds)."""

import json

import numpy as np
import pandas as pd
import pytest

from planner.tracks import TRACK_COLUMNS
from sumo_crowd.cli import main


def _tracks(n_episodes=6, steps=30, seed=0):
    rng = np.random.default_rng(seed)
    rows = []
    for e in range(n_episodes):
        robot = np.stack([np.linspace(-6, 6, steps), np.zeros(steps)], 1)
        for t in range(steps):
            rows.append((f"toy-{e}", t, 0.2 * t, "robot", "robot", *robot[t], 2.0, 0.0, 0.0, 2.0, 1.2))
        for p in range(3):
            pos, vel = rng.uniform(-4, 4, 2), rng.normal(0, 0.2, 2)
            for t in range(steps):
                away = pos - robot[t]
                pos = pos + vel + rng.normal(0, 0.02, 2) + (0.2 * away / np.linalg.norm(away) if np.linalg.norm(away) < 2 else 0)
                rows.append((f"toy-{e}", t, 0.2 * t, f"p{p}", "pedestrian", *pos, *(vel / 0.2), 0.0, 0.6, 0.6))
    return pd.DataFrame(rows, columns=list(TRACK_COLUMNS))


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    data = d / "data"
    data.mkdir()
    _tracks().to_parquet(data / "toy.parquet", index=False)
    cks = {}
    for la in ("1", "none"):
        ck = d / f"ck_{la}"
        code = main(["train", "--data", str(data), "--lookahead", la, "--epochs", "2", "--max-batches", "2",
                     "--hidden", "8", "--batch-size", "32", "--out", str(ck), "--quiet"])
        assert code == 0
        cks[la] = ck
    return d, data, cks


def test_train_writes_checkpoint_with_sidecar(trained):
    _, _, cks = trained
    meta = json.loads(cks["1"].with_name("ck_1.json").read_text())
    assert cks["1"].with_name("ck_1.pt").is_file()
    assert meta["lookahead"] == 1 and meta["architecture"]["hidden"] == 8
    assert meta["data"]["hash"] and meta["data"]["episodes"] == 6
    assert set(meta["split"]["test"]).isdisjoint(meta["split"]["train"] + meta["split"]["val"])
    assert np.isfinite(meta["validation"]["nll"]) and len(meta["training"]["history"]) >= 1


def test_evaluate_predictor_writes_metrics_table_and_figure(trained, capsys):
    d, data, cks = trained
    out = d / "eval"
    code = main(["evaluate-predictor", "--checkpoint", str(cks["1"]), str(cks["none"]), "--data", str(data),
                 "--out", str(out)])
    assert code == 0
    df = pd.read_csv(out / "metrics.csv", dtype={"lookahead": str})
    assert list(df.columns) == ["dataset", "scope", "model", "lookahead", "subset", "ade", "fde", "n"]
    assert set(df.dataset) == {"sim"} and df.scope.str.contains("held out").all()
    assert set(df.model) == {"rnn", "cv"} and set(df.lookahead) == {"1", "none"}
    assert set(df.subset) == {"all", "5m", "2m", "1m"}
    allrows = df[df.subset == "all"]
    assert (allrows.n > 0).all() and (allrows.ade > 0).all() and (allrows.fde >= allrows.ade).all()
    assert (out / "metrics.md").read_text().count("| rnn |") == 8 and (out / "fig_ade_fde_sim.png").stat().st_size > 1000
    diffs = pd.read_csv(out / "diffs.csv")
    pairs = set(zip(diffs.model, diffs.baseline))
    assert pairs == {("rnn 1", "cv"), ("rnn none", "cv"), ("rnn 1", "rnn none")}
    ci = diffs[diffs.clips > 1]
    assert len(diffs) == 3 * 4 * 2 and len(ci) and (ci.lo_pct <= ci.rel_pct).all() and (ci.rel_pct <= ci.hi_pct).all()
    assert diffs[diffs.clips == 1].lo_pct.isna().all()  # one clip: no interval
    code = main(["evaluate-predictor", "--checkpoint", str(cks["1"]), "--data", str(data), "--out", str(out), "--all"])
    assert code == 0
    assert pd.read_csv(out / "metrics.csv").n.max() > allrows.n.max()  # every clip vs the held-out fold


def test_bad_input_exits_2_with_a_message(trained, tmp_path, capsys):
    d, data, cks = trained
    assert main(["train", "--data", str(tmp_path / "missing"), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "junk.parquet").write_text("not parquet")
    assert main(["train", "--data", str(tmp_path / "junk.parquet"), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    assert "not readable Parquet" in capsys.readouterr().err
    bad = tmp_path / "bad"
    bad.with_name("bad.pt").write_bytes(b"garbage")
    bad.with_name("bad.json").write_text(cks["1"].with_name("ck_1.json").read_text())
    assert main(["evaluate-predictor", "--checkpoint", str(bad), "--data", str(data), "--out", str(tmp_path / "e")]) == 2
    assert "do not match the hash" in capsys.readouterr().err
    assert main(["train", "--data", "dut", "--dut-dir", str(tmp_path / "nodut"), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    assert "VCI DUT folder" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["train", "--data", str(data), "--lookahead", "9", "--out", str(tmp_path / "x")])
    assert exc.value.code == 2


def _vci_folders(root):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "planner"))
    from vci_testkit import write_clip

    for i in range(4):
        write_clip(root / "dut", f"intersection_0{i}", frames=300, fps=23.98)
        write_clip(root / "citr" / "vci_front", f"front_interaction_0{i}", frames=360, fps=29.97)
    write_clip(root / "citr" / "p2p_uni", "unidirection_no_vehicle_01", frames=360, fps=29.97, vehicle=False)
    return root / "dut", root / "citr"


def test_train_on_a_dataset_mix_and_score_each_dataset(tmp_path, capsys):
    dut_dir, citr_dir = _vci_folders(tmp_path)
    ck = tmp_path / "dut_only"
    args = ["--lookahead", "1", "--epochs", "1", "--max-batches", "2", "--hidden", "8", "--batch-size", "16", "--quiet"]
    assert main(["train", "--data", f"dut={dut_dir}", "--out", str(ck), *args]) == 0
    mix = tmp_path / "mix"
    assert main(["train", "--data", f"dut={dut_dir}", f"citr={citr_dir}", "--robot-vel", "--robot-prox", "--mirror",
                 "--close-weight", "2", "--out", str(mix), *args]) == 0
    meta = json.loads(mix.with_name("mix.json").read_text())
    assert [s["source"] for s in meta["data"]["sources"]] == ["dut", "citr"]
    assert meta["data"]["sources"][1]["fps"] == [29.97] and meta["architecture"]["robot_vel"]
    assert {c.split("-")[0] for c in meta["split"]["test"]} == {"dut", "citr"}
    out = tmp_path / "eval"
    assert main(["evaluate-predictor", "--checkpoint", str(ck), "--data", f"dut={dut_dir}", f"citr={citr_dir}",
                 "--out", str(out), "--bootstrap", "200"]) == 0
    df = pd.read_csv(out / "metrics.csv")
    scopes = df.groupby("dataset").scope.first()
    assert "held out" in scopes["dut"] and "never saw" in scopes["citr"]
    assert (out / "fig_ade_fde_citr.png").is_file() and (out / "fig_ade_fde_dut.png").is_file()
    n_citr = df[(df.dataset == "citr") & (df.subset == "all")].n.iloc[0]
    assert main(["evaluate-predictor", "--checkpoint", str(mix), "--data", f"citr={citr_dir}", "--out", str(out)]) == 0
    df2 = pd.read_csv(out / "metrics.csv")
    assert "held out" in df2.scope.iloc[0] and df2[df2.subset == "all"].n.iloc[0] < n_citr
    capsys.readouterr()
    for bad, msg in ((["--data", "citr=" + str(tmp_path / "nope")], "VCI CITR folder"),
                     (["--data", "kitti=x"], "unknown dataset 'kitti'"),
                     (["--data", "citr", "--citr-dir", str(tmp_path / "none")], "does not exist"),
                     (["--data", f"citr={citr_dir}@abc"], "not a number")):
        assert main(["train", *bad, "--out", str(tmp_path / "x"), "--quiet"]) == 2
        assert msg in capsys.readouterr().err
    assert main(["train", "--data", f"citr={citr_dir}", "--close-weight", "-1", "--out", str(tmp_path / "x")]) == 2
