import pytest

from sumo_crowd.errors import UserError
from sumo_crowd.planners import WORLD_PLANNERS, check_planner_name, make_planner, planner_names


def test_names_include_world_and_registry_planners():
    names = planner_names()
    assert names[: len(WORLD_PLANNERS)] == WORLD_PLANNERS
    from planner import registry

    assert set(registry.PLANNER_NAMES) <= set(names)


def test_world_planners_built_and_unknown_lists_names():
    assert make_planner("straight", budget_ms=5, iterations=3, seed=1).name == "straight"
    assert make_planner("sumo-driver").robot_mode == "sumo"
    with pytest.raises(UserError) as exc:
        make_planner("warp-drive")
    assert "straight" in str(exc.value) and "sumo-driver" in str(exc.value)
    with pytest.raises(UserError):
        check_planner_name("warp-drive")
    check_planner_name("straight")


def test_default_batch_planners_are_those_the_world_can_execute():
    from sumo_crowd.commands.batch import resolve_planners
    from sumo_crowd.planners import planner_action_kind

    assert planner_action_kind("straight-holonomic") == "holonomic" and planner_action_kind("straight") == "unicycle"
    assert make_planner("straight-holonomic").action_kind == "holonomic"
    sumo, orca = resolve_planners(None, "sumo"), resolve_planners(None, "orca")
    assert "straight-holonomic" not in sumo and "straight-holonomic" in orca and "straight" in sumo
    assert resolve_planners(["straight-holonomic"], "sumo") == ["straight-holonomic"]  # named: refused at start


def test_precision_option_reaches_the_rnn_predictor():
    from planner.predictors.defaults import default_path
    from sumo_crowd.planners import load_checkpoint_predictor

    p32 = make_planner("mcts-rnn", iterations=1, precision="float32")
    p16 = make_planner("mcts-rnn-sef2", iterations=1, precision="bfloat16")
    assert p32.predictor.precision == "float32" and p16.predictor.precision == "bfloat16"
    assert make_planner("straight", precision="float32").name == "straight"  # ignored by other planners
    with pytest.raises(UserError, match="unknown precision 'fp16'"):
        make_planner("mcts-rnn", precision="fp16")
    ckpt = default_path(1, "mixed")
    a = load_checkpoint_predictor(ckpt, precision="float32")
    assert load_checkpoint_predictor(ckpt, precision="float32") is a  # cached per precision
    b = make_planner("mcts-rnn", iterations=1, checkpoint=str(ckpt), precision="bfloat16").predictor
    assert b.precision == "bfloat16" and b.model is a.model


@pytest.mark.parametrize("data", ["vci", "vci_sumo"])
def test_checkpoint_option_selects_the_shipped_issue10_sets(data):
    """The planner's default stays issue 3's set; ``--checkpoint`` picks the DUT + CITR (+ SUMO) models."""
    from planner.predictors import checkpoint, defaults

    default = make_planner("mcts-rnn", iterations=1).predictor
    assert default.meta["weights_sha256"] == checkpoint.read_meta(defaults.default_path(1, defaults.PLANNER_DATA))["weights_sha256"]
    ckpt = defaults.default_path(1, data)
    chosen = make_planner("mcts-rnn", iterations=1, checkpoint=str(ckpt)).predictor
    assert chosen.meta["weights_sha256"] == checkpoint.read_meta(ckpt)["weights_sha256"] != default.meta["weights_sha256"]
    assert chosen.model.config.agent_frame and chosen.model.config.robot_vel and chosen.model.config.robot_prox
