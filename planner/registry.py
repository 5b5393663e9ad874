"""Planner names (as used by the CLI) and their construction.

``mcts-rnn`` / ``mcts-rnn-sef2``: MCTS with the learnt response RNN (SEF1 / SEF2);
``mcts-cv``: the same MCTS with the constant-velocity predictor (option ``lanes=True``: the lane-following
predictor, :mod:`planner.predictors.lanes`, ``rollout_s=S`` its roll-outs); ``potential-field``: the reactive
baseline. The RNN is loaded lazily (``planner.predictors.defaults.load_default(lookahead=1)``).

SARL (:mod:`planner.sarl`), holonomic unless said otherwise:

==================  =========================================================================================
``sarl``            the authors' published weights, ORCA look-ahead with the humans' PRIVILEGED true goals
``sarl-cv``         the published weights, constant-velocity look-ahead (any world)
``sarl-orca-vel``   the published weights, ORCA look-ahead without goals (each human prefers its velocity)
``sarl-trained``    our ``sumo-crowd train-sarl`` network (shipped), ORCA look-ahead, privileged goals
``sarl-cv-trained`` our network, constant-velocity look-ahead
``sarl-cv-unicycle`` our unicycle network (CrowdNav's unicycle action set), constant-velocity look-ahead
==================  =========================================================================================

Option ``sarl_checkpoint=PATH`` (a ``train-sarl`` checkpoint pair) replaces the weights of any ``sarl*``
planner; its kinematics come from the checkpoint.

The ``mcts-rnn*`` planners default to ``torch_threads=1``: building one calls
``torch.set_num_threads(1)``, which is PROCESS-GLOBAL (pass ``torch_threads=None`` to leave torch's
setting alone, or another count). One batched RNN step per iteration is too small to gain from more
intra-op threads, and on a shared 2-core machine 2 threads make each step many times slower.
"""

from __future__ import annotations

from planner.types import Planner

SARL_PLANNERS = {
    # name: (shipped checkpoint, look-ahead, goal source of the ORCA look-ahead)
    "sarl": ("PUBLISHED", "orca", "privileged"),
    "sarl-cv": ("PUBLISHED", "cv", "privileged"),
    "sarl-orca-vel": ("PUBLISHED", "orca", "velocity"),
    "sarl-trained": ("TRAINED_HOLONOMIC", "orca", "privileged"),
    "sarl-cv-trained": ("TRAINED_HOLONOMIC", "cv", "privileged"),
    "sarl-cv-unicycle": ("TRAINED_UNICYCLE", "cv", "privileged"),
}
PLANNER_NAMES = ("mcts-rnn", "mcts-rnn-sef2", "mcts-cv", "potential-field", *SARL_PLANNERS)
HOLONOMIC_PLANNERS = tuple(n for n in SARL_PLANNERS if "unicycle" not in n)
"""The planners whose actions are holonomic (the world side leaves them out where none can be executed)."""
_SARL_CACHE: dict = {}

PRESETS: dict[str, dict] = {
    "default": {},
    # The paper's configuration (Eiffert et al. 2020): its 25 actions, plain UCT over randomly ordered
    # expansions, SEF scores only, no safety layer, no drivable map.
    "paper": dict(actions="paper", normalise=False, widen=None, goal_norm=False, prior=False, ics=False,
                  choose_share=None, safety=False, use_map=False),
}
SAFETY_DEFAULT = {"mcts-rnn": True, "mcts-rnn-sef2": True, "mcts-cv": True, "potential-field": False,
                  **{n: False for n in SARL_PLANNERS}}
"""Whether a planner wears :class:`planner.safety_filter.SafetyFilter` unless ``safety=`` says otherwise
(the potential field stays the paper's reactive baseline). SARL never does: the filter substitutes actions
of the world's unicycle (acceleration) set, while SARL plans over its own velocity set (holonomic, or
CrowdNav's unicycle speeds and turns), so ``safety=True`` on a SARL planner is refused."""
PRESET_PLANNERS = ("mcts-rnn", "mcts-rnn-sef2", "mcts-cv")
"""The planners a preset configures (the others are built as they are under any preset)."""


class UnknownPlannerError(KeyError, ValueError):
    """An unknown planner name (catch it as KeyError or ValueError)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def _mcts_config(budget_ms, iterations, seed, sef, kw):
    from planner.mcts_planner import PlannerConfig

    kw = dict(kw)
    if budget_ms is not None:
        kw["budget_ms"] = float(budget_ms)
    if iterations is not None:
        kw["iterations"] = int(iterations)
    kw.setdefault("sef", sef)
    return PlannerConfig(seed=int(seed), **kw)


def make_planner(name: str, *, budget_ms: float | None = None, iterations: int | None = None, seed: int = 0,
                 preset: str = "default", safety: bool | None = None, **kw) -> Planner:
    """Build a planner by name. ``budget_ms``/``iterations`` set the search budget (MCTS only);
    ``preset`` ("default" | "paper") a named configuration (:data:`PRESETS`; explicit keywords win);
    ``safety`` wraps the planner in the safety filter (default: :data:`SAFETY_DEFAULT`); other keywords
    go to the planner's config (e.g. ``k=10``, ``max_depth=12``, ``predictor=...``).
    """
    if name not in PLANNER_NAMES:
        raise UnknownPlannerError(f"unknown planner {name!r}; valid planners: {', '.join(PLANNER_NAMES)}")
    if preset not in PRESETS:
        raise ValueError(f"unknown preset {preset!r}; valid presets: {', '.join(PRESETS)}")
    wanted = dict(PRESETS[preset]) if name in PRESET_PLANNERS else {}
    wanted.update(kw)
    kw = wanted
    preset_safety = kw.pop("safety", None)
    if safety is None:
        safety = SAFETY_DEFAULT[name] if preset_safety is None else preset_safety
    if safety and name in SARL_PLANNERS:
        raise ValueError(f"{name} cannot wear the safety filter (it plans over SARL's own velocity actions)")
    if (kw.get("lanes") or kw.get("rollout_s") is not None) and name != "mcts-cv":
        raise ValueError(f"options lanes and rollout_s (the lane-following predictor) apply to mcts-cv only, not {name}")
    if kw.get("rollout_s") is not None and not kw.get("lanes"):
        raise ValueError("option rollout_s needs lanes=True (the lane-following predictor's roll-outs)")
    planner = _build(name, budget_ms, iterations, seed, kw)
    if safety:
        from planner.safety_filter import SafetyFilter

        planner = SafetyFilter(planner)
    return planner


def _build(name, budget_ms, iterations, seed, kw) -> Planner:
    if name == "potential-field":
        from planner.baselines.potential_field import PotentialFieldPlanner

        return PotentialFieldPlanner(**kw)
    if name in SARL_PLANNERS:
        return _make_sarl(name, seed, kw)

    from planner.mcts_planner import MCTSPlanner

    predictor = kw.pop("predictor", None)
    lanes = bool(kw.pop("lanes", False))
    rollout_s = kw.pop("rollout_s", None)
    if name == "mcts-cv":
        if predictor is None and lanes:  # vehicles follow the map's lanes (planner/predictors/lanes.py)
            from planner.predictors.lanes import LanePredictor

            predictor = LanePredictor(rollout_s=None if rollout_s is None else float(rollout_s))
        elif predictor is None:
            from planner.predictors.constant_velocity import ConstantVelocityPredictor

            predictor = ConstantVelocityPredictor()
        return MCTSPlanner(predictor, _mcts_config(budget_ms, iterations, seed, "sef1", kw), name=name)
    if predictor is None:
        from planner.predictors.defaults import load_default

        predictor = load_default(1)
    sef = "sef2" if name == "mcts-rnn-sef2" else "sef1"
    kw.setdefault("torch_threads", 1)
    return MCTSPlanner(predictor, _mcts_config(budget_ms, iterations, seed, sef, kw), name=name)


def load_sarl(path):
    """(network, sidecar) of a SARL checkpoint pair, cached per process by path, size and mtime
    (``SARLCheckpointError``, a ValueError, on any problem)."""
    import os
    from pathlib import Path

    from planner.predictors.checkpoint import paths
    from planner.sarl.checkpoint import SARLCheckpointError, load

    pt, _ = paths(path)
    try:
        st = os.stat(pt)
    except OSError:
        raise SARLCheckpointError(f"SARL checkpoint weights {pt} are missing") from None
    key = (str(Path(pt).resolve()), st.st_size, st.st_mtime_ns)
    if key not in _SARL_CACHE:
        _SARL_CACHE[key] = load(path)
    return _SARL_CACHE[key]


def _make_sarl(name: str, seed: int, kw: dict):
    from planner.sarl import checkpoint
    from planner.sarl.policy import SARLPlanner

    shipped, lookahead, goals = SARL_PLANNERS[name]
    path = kw.pop("sarl_checkpoint", None) or getattr(checkpoint, shipped)
    network, meta = load_sarl(path)
    kw.setdefault("goals", goals)
    return SARLPlanner(network, meta, lookahead=lookahead, seed=int(seed), name=name, **kw)
