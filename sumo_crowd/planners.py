"""World-side planner registry: the world's own planners plus everything in ``planner.registry``.

World planners:

* ``straight``: drive at the goal with no avoidance (:class:`planner.baselines.straight.StraightPlanner`);
* ``straight-holonomic``: the same at full speed with holonomic actions (worlds that execute them: ORCA);
* ``sumo-driver``: the robot is left to SUMO's own driver model on a route to the goal. It is not a
  planner that gets called: the episode starts the simulator with ``robot_mode="sumo"``.

``planner.registry`` (the MCTS planners and other baselines) is imported lazily so the world side
works before, or without, it.

Option ``checkpoint=PATH`` (``x``, ``x.pt`` or ``x.json`` of a ``sumo-crowd train`` checkpoint pair):
the ``mcts-rnn*`` planners use that response RNN instead of the shipped default
(``planner.predictors.defaults``); the other planners ignore it, so one option set serves a whole
batch. ``checkpoint_sha256=HEX`` (optional) must equal the SHA-256 of the ``.pt`` file: a batch that is
resumed refuses a checkpoint that changed since it started. A missing, corrupt or mismatched checkpoint
raises :class:`UserError` (exit code 2 at the CLI). Loaded checkpoints are cached per process by path,
size, modification time and precision.

Option ``precision`` (``"auto"`` | ``"float32"`` | ``"bfloat16"``): the number format of the response
RNN's decoder step for the ``mcts-rnn*`` planners (default ``"auto"``: bfloat16 where the CPU multiplies
it natively, see ``planner.predictors.precision``); the other planners ignore it.

Option ``sarl_checkpoint=PATH`` (a ``sumo-crowd train-sarl`` pair) does for the ``sarl*`` planners
what ``checkpoint`` does for ``mcts-rnn*`` (``sarl_checkpoint_sha256`` likewise); the others ignore it. A SARL planner that cannot be
built (bad checkpoint, ``pyrvo`` missing for the ORCA look-ahead) is a :class:`UserError`.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

from planner.registry import PRESET_PLANNERS
from planner.types import Action, Observation, PlannerContext
from sumo_crowd.errors import UserError

WORLD_PLANNERS = ("straight", "straight-holonomic", "sumo-driver")
HOLONOMIC_PLANNERS = ("straight-holonomic",)
"""Planners whose actions are holonomic (``planner.registry`` may list its own as HOLONOMIC_PLANNERS)."""
RNN_PREFIX = "mcts-rnn"
SARL_PREFIX = "sarl"
_PREDICTOR_CACHE: dict = {}


class SumoDriver:
    """Marker planner: the backend's own driver model moves the robot (``robot_mode = "sumo"``)."""

    name = "sumo-driver"
    robot_mode = "sumo"

    def __init__(self, **_ignored):
        self.last_info: dict = {}

    def reset(self, context: PlannerContext, seed: int) -> None:
        self.last_info = {}

    def plan(self, obs: Observation) -> Action:  # pragma: no cover - never called by the loop
        raise RuntimeError("sumo-driver is driven by the simulator; its plan() is never called")


def _registry():
    try:
        return importlib.import_module("planner.registry")
    except ModuleNotFoundError as exc:
        if exc.name in ("planner.registry",):
            return None
        raise


def planner_names() -> tuple[str, ...]:
    """Every planner name ``make_planner`` accepts: world planners first, then planner.registry's."""
    reg = _registry()
    extra = tuple(n for n in getattr(reg, "PLANNER_NAMES", ()) if n not in WORLD_PLANNERS) if reg else ()
    return WORLD_PLANNERS + extra


def planner_action_kind(name: str) -> str:
    """The kind of action planner ``name`` sends (without building it): "holonomic" or "unicycle"."""
    reg = _registry()
    holonomic = HOLONOMIC_PLANNERS + tuple(getattr(reg, "HOLONOMIC_PLANNERS", ()) if reg else ())
    return "holonomic" if name in holonomic else "unicycle"


def check_planner_name(name: str) -> None:
    """Raise UserError naming the valid planners when ``name`` is unknown."""
    if name not in planner_names():
        raise UserError(f"unknown planner {name!r}; valid planners: {', '.join(planner_names())}")


def uses_checkpoint(name: str) -> bool:
    """Whether planner ``name`` takes a response-RNN checkpoint (the ``mcts-rnn*`` family)."""
    return name.startswith(RNN_PREFIX)


def uses_sarl_checkpoint(name: str) -> bool:
    """Whether planner ``name`` takes a SARL value-network checkpoint (the ``sarl*`` family)."""
    return name.startswith(SARL_PREFIX)


def sarl_checkpoint_sha256(path) -> str:
    """SHA-256 of a SARL checkpoint's ``.pt`` after checking that the pair loads; UserError otherwise."""
    from planner.predictors.checkpoint import paths
    from planner.registry import load_sarl
    from planner.sarl.checkpoint import file_sha256

    try:
        load_sarl(path)
    except ValueError as exc:
        raise UserError(f"bad SARL checkpoint: {exc}") from None
    return file_sha256(paths(path)[0])


def sarl_checkpoint_options(path) -> dict:
    """Planner options choosing the SARL checkpoint ``path`` (absolute path + SHA-256, checked to load)."""
    return {"sarl_checkpoint_sha256": sarl_checkpoint_sha256(path), "sarl_checkpoint": str(Path(path).resolve())}


def checkpoint_sha256(path) -> str:
    """SHA-256 of the checkpoint's ``.pt`` file; UserError when it is missing."""
    import hashlib

    from planner.predictors.checkpoint import paths

    pt, _ = paths(path)
    if not pt.is_file():
        raise UserError(f"checkpoint weights {pt} are missing (give CKPT, CKPT.pt or CKPT.json of a `sumo-crowd train` pair)")
    return hashlib.sha256(pt.read_bytes()).hexdigest()


def check_precision(precision) -> str:
    """``precision`` if it is a valid decoder precision, else UserError naming the valid ones."""
    from planner.predictors.precision import PRECISIONS

    if precision not in PRECISIONS:
        raise UserError(f"unknown precision {precision!r}; valid: {', '.join(PRECISIONS)}")
    return precision


def load_checkpoint_predictor(path, sha256: str | None = None, precision: str = "auto"):
    """The :class:`~planner.predictors.rnn_predictor.RNNPredictor` of a checkpoint pair (cached per
    process) in ``precision``. Every problem is a UserError naming the file."""
    from planner.predictors.checkpoint import CheckpointError, load, paths
    from planner.predictors.rnn_predictor import RNNPredictor

    pt, js = paths(path)
    try:
        st = os.stat(pt)
    except OSError:
        raise UserError(f"checkpoint weights {pt} are missing (give CKPT, CKPT.pt or CKPT.json of a `sumo-crowd train` pair)") from None
    if sha256 is not None and checkpoint_sha256(path) != sha256:
        raise UserError(f"checkpoint {pt} changed: its SHA-256 is not the recorded {sha256}")
    from planner.predictors.precision import resolve

    want = resolve(check_precision(precision))
    key = (str(Path(pt).resolve()), st.st_size, st.st_mtime_ns)
    cached = _PREDICTOR_CACHE.get(key)
    if cached is None:
        try:
            model, meta = load(path)
        except CheckpointError as exc:
            raise UserError(f"bad checkpoint: {exc}") from None
        _PREDICTOR_CACHE.clear()  # one model per process is the common case
        cached = _PREDICTOR_CACHE[key] = (model, meta, {})
    model, meta, by_precision = cached
    predictor = by_precision.get(want)
    if predictor is None:
        predictor = by_precision[want] = RNNPredictor(model, meta=meta, precision=want)
    return predictor


def with_default_checkpoint(name: str, spec, options: dict | None) -> dict:
    """``options`` plus the scenario's ``default_checkpoint`` (and its SHA-256) for an ``mcts-rnn*``
    planner given no ``checkpoint`` / ``predictor`` (highway-env scenarios ship their own model)."""
    out = dict(options or {})
    default = getattr(spec, "default_checkpoint", None)
    if default and uses_checkpoint(name) and "checkpoint" not in out and "predictor" not in out:
        out["checkpoint"] = str(default)
        out["checkpoint_sha256"] = checkpoint_sha256(default)
    return out


def with_scenario_options(name: str, spec, options: dict | None) -> dict:
    """``options`` plus the scenario's ``traffic_options`` for an MCTS planner (explicit options win;
    none under ``preset="paper"``, the paper's exact configuration); ``mcts-cv`` then also gets
    ``lanes=True`` (the cars predicted along their lanes)."""
    out = dict(options or {})
    extra = getattr(spec, "traffic_options", None) or {}
    if not extra or name not in PRESET_PLANNERS or out.get("preset", "default") == "paper" \
            or out.get("use_map", True) is False:  # the manners read the map: none for a planner told to ignore it
        return out
    for key, value in extra.items():
        out.setdefault(key, value)
    if name == "mcts-cv" and "predictor" not in out:
        out.setdefault("lanes", True)
    return out


def scenario_planner_options(name: str, spec, options: dict | None) -> dict:
    """What a planner called ``name`` gets on the scenario ``spec``: ``options`` plus the scenario's
    default model (:func:`with_default_checkpoint`) and traffic options (:func:`with_scenario_options`).
    Every place that builds a planner by name for a scenario goes through here."""
    return with_scenario_options(name, spec, with_default_checkpoint(name, spec, options))


def make_planner(name: str, **options):
    """A fresh planner by name. Options (``budget_ms``, ``iterations``, ``seed``, ...) go to the
    planner's factory; world planners ignore the search options. ``checkpoint`` (and
    ``checkpoint_sha256``) choose the ``mcts-rnn*`` model, ``precision`` its decoder's number format
    (see the module doc).
    """
    ckpt = options.pop("checkpoint", None)
    ckpt_sha = options.pop("checkpoint_sha256", None)
    precision = options.pop("precision", None)
    if precision is not None:
        check_precision(precision)
    if ckpt is not None and uses_checkpoint(name) and "predictor" not in options:
        options["predictor"] = load_checkpoint_predictor(ckpt, ckpt_sha, precision or "auto")
    elif precision is not None and uses_checkpoint(name):
        given = options.get("predictor")
        if given is None:  # the shipped default (what planner.registry loads), in this precision
            from planner.predictors.defaults import load_default

            options["predictor"] = load_default(1, precision=precision)
        elif hasattr(given, "with_precision"):
            options["predictor"] = given.with_precision(precision)
    sarl_ckpt = options.pop("sarl_checkpoint", None)
    sarl_sha = options.pop("sarl_checkpoint_sha256", None)
    if sarl_ckpt is not None and uses_sarl_checkpoint(name):
        if sarl_sha is not None and sarl_checkpoint_sha256(sarl_ckpt) != sarl_sha:
            raise UserError(f"SARL checkpoint {sarl_ckpt} changed: its SHA-256 is not the recorded {sarl_sha}")
        options["sarl_checkpoint"] = sarl_ckpt
    if name in WORLD_PLANNERS:
        options.pop("preset", None)  # a configuration of the searching planners only
    if name == "straight":
        from planner.baselines.straight import StraightPlanner

        return StraightPlanner(**options)
    if name == "straight-holonomic":
        from planner.baselines.straight import HolonomicStraightPlanner

        return HolonomicStraightPlanner(**options)
    if name == "sumo-driver":
        return SumoDriver(**options)
    reg = _registry()
    if reg is not None and name in getattr(reg, "PLANNER_NAMES", ()):
        if not uses_sarl_checkpoint(name):
            return reg.make_planner(name, **options)
        try:
            return reg.make_planner(name, **options)
        except (ValueError, ImportError) as exc:
            raise UserError(f"planner {name}: {exc}") from None
    raise UserError(f"unknown planner {name!r}; valid planners: {', '.join(planner_names())}")
