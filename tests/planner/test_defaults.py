"""The shipped default predictors: the training-data sets, their sidecars, and the planner's choice."""

import pytest

from planner.predictors import checkpoint, defaults


def _sources(meta):
    return sorted({s["source"] for s in meta["data"]["sources"]})


@pytest.mark.parametrize("data", defaults.DATASETS)
@pytest.mark.parametrize("lookahead", [1, None])
def test_both_sets_load_and_say_what_they_were_trained_on(data, lookahead):
    assert lookahead in defaults.available(data), f"{defaults.default_name(lookahead, data)} missing"
    p = defaults.load_default(lookahead, data=data)
    assert p.lookahead == lookahead
    meta = p.meta
    assert meta["data"]["hash"] and meta["data"]["windows"] > 0
    want = {"dut": ["dut"], "mixed": ["dut", "parquet"], "vci": ["citr", "dut"], "vci_sumo": ["citr", "dut", "parquet"]}
    assert _sources(meta) == want[data]
    if data == "dut":
        assert meta["data"]["clips"] == 21
    if "parquet" in want[data]:  # SUMO episodes from `sumo-crowd collect`
        sumo = [s for s in meta["data"]["sources"] if s["source"] == "parquet"]
        assert sum(s["episodes"] for s in sumo) >= 100
        assert meta["data"]["clips"] > 21
        assert "sumo-crowd train" in meta["training"]["command"] and " --data dut " in meta["training"]["command"]
    if data.startswith("vci"):  # the issue-10 recipe, frame rates detected per dataset
        arch = meta["architecture"]
        assert arch["agent_frame"] and (lookahead is None or (arch["robot_vel"] and arch["robot_prox"]))
        fps = {s["source"]: s["fps"] for s in meta["data"]["sources"] if s["source"] in ("dut", "citr")}
        assert fps == {"dut": [23.98], "citr": [29.97]}


def test_names_are_distinct_and_the_evaluation_set_has_the_fig3_lookaheads():
    assert defaults.default_name(1, "dut") == "response_rnn_dt1"
    assert defaults.default_name(None, "mixed") == "response_rnn_mixed_none"
    assert defaults.default_name(1, "vci_sumo") == "response_rnn_vci_sumo_dt1"
    assert len({defaults.default_name(1, d) for d in defaults.DATASETS}) == len(defaults.DATASETS)
    assert defaults.default_path(1) == defaults.default_path(1, defaults.EVALUATION_DATA)  # evaluate-predictor's set
    assert {None, 0, 1, 2, 3} <= set(defaults.available())  # the Fig. 3 set (dt4 not trained: docs/robot_response.md)
    assert set(defaults.available(defaults.FALLBACK_DATA[-1])) == set(defaults.LOOKAHEADS)
    for la in defaults.LOOKAHEADS:  # every lookahead loads from some set
        assert la in defaults.available(defaults.planner_data(la))
    with pytest.raises(ValueError, match="data must be one of"):
        defaults.default_name(1, "sumo")
    with pytest.raises(ValueError, match="data must be one of"):
        defaults.load_default(1, data="sumo")


def test_planner_default_is_planner_data_where_shipped_else_dut():
    p = defaults.load_default(1)
    want = checkpoint.read_meta(defaults.default_path(1, defaults.PLANNER_DATA))["weights_sha256"]
    assert p.meta["weights_sha256"] == want
    assert defaults.planner_data(1) == defaults.PLANNER_DATA
    missing = [la for la in defaults.LOOKAHEADS if la not in defaults.available(defaults.PLANNER_DATA)]
    assert missing, "expected some lookahead without a planner-set model"
    for la in missing:
        first = next(d for d in defaults.FALLBACK_DATA if la in defaults.available(d))
        assert defaults.planner_data(la) == first
        assert defaults.load_default(la).meta["weights_sha256"] == checkpoint.read_meta(
            defaults.default_path(la, first))["weights_sha256"]


@pytest.mark.parametrize("data", ["mixed", "vci", "vci_sumo"])
def test_every_set_holds_out_the_same_dut_clips(data):
    """So the sets are scored on the same held-out DUT windows by `evaluate-predictor`."""
    test_dut = set(checkpoint.read_meta(defaults.default_path(1, "dut"))["split"]["test"])
    meta = checkpoint.read_meta(defaults.default_path(1, data))
    assert test_dut and {c for c in meta["split"]["test"] if c.startswith("dut-")} == test_dut
    assert not test_dut & set(meta["split"]["train"] + meta["split"]["val"])


def test_vci_sets_hold_out_the_same_citr_clips():
    tests = [{c for c in checkpoint.read_meta(defaults.default_path(la, d))["split"]["test"] if c.startswith("citr-")}
             for d in ("vci", "vci_sumo") for la in defaults.available(d)]
    assert tests[0] and all(t == tests[0] for t in tests)


def test_missing_mixed_checkpoint_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setattr(defaults, "MODELS_DIR", tmp_path)
    with pytest.raises(checkpoint.CheckpointError, match="lookahead 1 trained on 'mixed' data"):
        defaults.load_default(1, data="mixed")
    assert defaults.available("mixed") == []
