"""The shipped default predictors (``planner/predictors/models/``, see the README there).

Two sets are shipped, told apart by the data they were trained on (``data=``):

* ``"dut"``: ``response_rnn_{none,dt0..dt5}``, trained on the real VCI DUT tracks only. These are the
  models of the DUT validation (the paper's Experiment 1); ``sumo-crowd evaluate-predictor`` with no
  ``--checkpoint`` evaluates this set (``available()`` / ``default_path()`` default to it).
* ``"mixed"``: ``response_rnn_mixed_{none,dt1}``, trained on VCI DUT plus SUMO episodes from
  ``sumo-crowd collect`` (the data the planner runs on).

``load_default(lookahead)`` with no ``data`` gives the planner's model: the set named by
``PLANNER_DATA`` (chosen by measured MCTS success / collision rates in SUMO, see ``docs/predictor.md``)
when it ships that lookahead, else the DUT set (the only one with every lookahead).
"""

from __future__ import annotations

from pathlib import Path

from planner.predictors.checkpoint import CheckpointError, load, paths
from planner.predictors.rnn_predictor import RNNPredictor

MODELS_DIR = Path(__file__).resolve().parent / "models"
LOOKAHEADS = (None, 0, 1, 2, 3, 4, 5)
DATASETS = ("dut", "mixed")
_PREFIX = {"dut": "response_rnn", "mixed": "response_rnn_mixed"}

PLANNER_DATA = "mixed"
"""The training-data set of the planner-facing default (``load_default(1)``, used by ``mcts-rnn``).
Measured (docs/predictor.md, 40 SUMO episodes): mcts-rnn collided 8/40 with the mixed dt1 model, 12/40
with the DUT-only one, same successes. Re-measure if SEF1's uncertainty term changes (with sigma floored
at the CV schedule the DUT-only model planned best)."""


def _check(lookahead, data: str) -> None:
    if data not in DATASETS:
        raise ValueError(f"data must be one of {', '.join(DATASETS)}, got {data!r}")
    if lookahead is not None and lookahead not in LOOKAHEADS:
        raise ValueError(f"lookahead must be None or 0..5, got {lookahead!r}")


def default_name(lookahead: int | None, data: str = "dut") -> str:
    _check(lookahead, data)
    suffix = "none" if lookahead is None else f"dt{int(lookahead)}"
    return f"{_PREFIX[data]}_{suffix}"


def default_path(lookahead: int | None = 1, data: str = "dut") -> Path:
    return MODELS_DIR / default_name(lookahead, data)


def _shipped(lookahead, data: str) -> bool:
    return all(p.is_file() for p in paths(default_path(lookahead, data)))


def available(data: str = "dut") -> list[int | None]:
    """Lookaheads for which a shipped checkpoint pair of this data set exists."""
    _check(None, data)
    return [la for la in LOOKAHEADS if _shipped(la, data)]


def planner_data(lookahead: int | None = 1) -> str:
    """The data set ``load_default(lookahead)`` picks when ``data`` is not given."""
    _check(lookahead, PLANNER_DATA)
    return PLANNER_DATA if _shipped(lookahead, PLANNER_DATA) else "dut"


def load_default(lookahead: int | None = 1, data: str | None = None, precision: str = "auto") -> RNNPredictor:
    """The shipped response RNN for this lookahead (None = no robot input) as a Predictor.

    ``data``: ``"dut"`` (DUT-only set), ``"mixed"`` (DUT + SUMO) or None (the planner's choice,
    :func:`planner_data`). ``precision``: the decoder step's number format (``"auto"``, ``"float32"``,
    ``"bfloat16"``; see :class:`~planner.predictors.rnn_predictor.RNNPredictor`)."""
    if data is None:
        data = planner_data(lookahead)
    path = default_path(lookahead, data)
    pt, js = paths(path)
    if not pt.is_file() or not js.is_file():
        have = ", ".join("none" if a is None else str(a) for a in available(data)) or "none at all"
        raise CheckpointError(
            f"no shipped response-RNN checkpoint for lookahead {lookahead} trained on {data!r} data ({pt.name} + "
            f"{js.name} in {MODELS_DIR}); shipped {data!r} lookaheads: {have}. Train one with `sumo-crowd train` "
            f"(see {MODELS_DIR / 'README.md'})."
        )
    model, meta = load(path)
    return RNNPredictor(model, meta=meta, precision=precision)
