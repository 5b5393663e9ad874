"""Response-RNN checkpoints trained on world-side data that ``planner/predictors/models`` does not hold.

``highway_intersection_dt1.{pt,json}``: lookahead 1, trained with ``sumo-crowd train`` on
highway-env ``intersection-v0`` tracks from ``sumo-crowd collect --sim highway`` (the JSON sidecar
holds the data description, split, validation metrics and the exact command). The ``mcts-rnn*``
planners use it on ``intersection-v0`` when no ``--checkpoint`` is given
(``HighwaySpec.default_checkpoint``). Shipped as package data (``*.pt`` / ``*.json`` globs).

``orca_mixed_dt1.{pt,json}``: lookahead 1, dt 0.25 s, trained with ``sumo-crowd train`` on 10,000
``orca_mixed`` scenes from ``sumo-crowd collect --sim orca`` (the paper's third dataset; the exact command
and data hash are in the sidecar, the study in ``docs/orca.md``). The ``mcts-rnn*`` planners use it in
every ORCA scenario when no ``--checkpoint`` is given (``OrcaSpec.default_checkpoint``).
"""

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent
