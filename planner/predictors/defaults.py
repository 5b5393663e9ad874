"""The shipped default predictors (``planner/predictors/models/``, see the README there).

The sets shipped, told apart by the data they were trained on (``data=``):

* ``"vci"``: ``response_rnn_vci_{none,dt0,dt1,dt2,dt3,dt5}`` (no dt4), trained on the real VCI DUT and CITR tracks, with the
  issue-10 inputs (agent heading frame, robot velocity and close-range vector, mirror augmentation).
  The models of the validation (the paper's Experiment 1 on both datasets); ``sumo-crowd
  evaluate-predictor`` with no ``--checkpoint`` evaluates this set (``EVALUATION_DATA``).
* ``"vci_sumo"``: ``response_rnn_vci_sumo_{none,dt1}``, the same recipe on DUT + CITR + SUMO episodes
  from ``sumo-crowd collect`` (the data the planner runs on).
* ``"dut"`` / ``"mixed"``: the earlier sets (issue 3): ``response_rnn_{none,dt0..dt5}`` on DUT only and
  ``response_rnn_mixed_{none,dt1}`` on DUT + SUMO, relative robot position only; kept for comparison.

``load_default(lookahead)`` with no ``data`` gives the planner's model: the set named by
``PLANNER_DATA`` when it ships that lookahead, else the first of ``FALLBACK_DATA`` that does.
"""

from __future__ import annotations

from pathlib import Path

from planner.predictors.checkpoint import CheckpointError, load, paths
from planner.predictors.rnn_predictor import RNNPredictor

MODELS_DIR = Path(__file__).resolve().parent / "models"
LOOKAHEADS = (None, 0, 1, 2, 3, 4, 5)
DATASETS = ("dut", "mixed", "vci", "vci_sumo")
_PREFIX = {"dut": "response_rnn", "mixed": "response_rnn_mixed", "vci": "response_rnn_vci",
           "vci_sumo": "response_rnn_vci_sumo"}
EVALUATION_DATA = "vci"
"""The set ``evaluate-predictor`` scores when given no checkpoint (the Fig. 3 set)."""
FALLBACK_DATA = ("vci", "dut")
"""Where ``load_default`` looks, in order, when the planner's set does not ship a lookahead."""

PLANNER_DATA = "mixed"
"""The training-data set of the planner-facing default (``load_default(1)``, used by ``mcts-rnn`` in the
SUMO and kinematic worlds). Kept at issue 3's DUT + SUMO set: the SUMO results so far were measured with
it (docs/predictor.md, 40 SUMO episodes: 8/40 collisions with the mixed dt1 model, 12/40 with the
DUT-only one). Issue 10 (docs/robot_response.md): on held-out DUT and CITR clips and unseen SUMO episodes
the DUT + CITR + SUMO dt1 model (``vci_sumo``) is below or level with this one on every dataset (DUT ADE
-10 % vs CV, CITR -8 %, SUMO level with CV; this set: -7 %, -1 %, +3 %); its closed-loop A/B is in
docs/robot_response.md ("Planner A/B"). Select it with ``--checkpoint`` (the path of
``default_path(1, "vci_sumo")``)."""


def _check(lookahead, data: str) -> None:
    if data not in DATASETS:
        raise ValueError(f"data must be one of {', '.join(DATASETS)}, got {data!r}")
    if lookahead is not None and lookahead not in LOOKAHEADS:
        raise ValueError(f"lookahead must be None or 0..5, got {lookahead!r}")


def default_name(lookahead: int | None, data: str = EVALUATION_DATA) -> str:
    _check(lookahead, data)
    suffix = "none" if lookahead is None else f"dt{int(lookahead)}"
    return f"{_PREFIX[data]}_{suffix}"


def default_path(lookahead: int | None = 1, data: str = EVALUATION_DATA) -> Path:
    return MODELS_DIR / default_name(lookahead, data)


def _shipped(lookahead, data: str) -> bool:
    return all(p.is_file() for p in paths(default_path(lookahead, data)))


def available(data: str = EVALUATION_DATA) -> list[int | None]:
    """Lookaheads for which a shipped checkpoint pair of this data set exists."""
    _check(None, data)
    return [la for la in LOOKAHEADS if _shipped(la, data)]


def planner_data(lookahead: int | None = 1) -> str:
    """The data set ``load_default(lookahead)`` picks when ``data`` is not given."""
    _check(lookahead, PLANNER_DATA)
    for data in (PLANNER_DATA, *FALLBACK_DATA):
        if _shipped(lookahead, data):
            return data
    return PLANNER_DATA  # nothing shipped: load_default names the planner's set in its error


def load_default(lookahead: int | None = 1, data: str | None = None, precision: str = "auto") -> RNNPredictor:
    """The shipped response RNN for this lookahead (None = no robot input) as a Predictor.

    ``data``: one of ``DATASETS`` or None (the planner's choice, :func:`planner_data`). ``precision``: the
    decoder step's number format (``"auto"``, ``"float32"``, ``"bfloat16"``; see
    :class:`~planner.predictors.rnn_predictor.RNNPredictor`)."""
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
