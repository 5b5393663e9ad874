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

``orca_mixed_none`` and ``orca_mixed_social_dt1`` (issue 22): the Experiment 1 pair, no robot input and
lookahead 1, trained in one recipe on 5,000 ``orca_mixed`` scenes collected with the robot starting at
1 m/s (agent heading frame, mirror augmentation, neighbour features; dt1 also the robot's velocity and a
close-range vector): same data hash and split, so ``sumo-crowd evaluate-predictor --checkpoint`` with both
compares them on any held-out ORCA set. Not the planner's default (no closed-loop A/B yet; ``docs/orca.md``).
"""

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent
