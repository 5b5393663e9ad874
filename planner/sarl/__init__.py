"""SARL (Chen et al., "Crowd-Robot Interaction", ICRA 2019): an attention-based value network that picks
each action by a one-step look-ahead, the deep-RL baseline of Eiffert et al. (ICRA 2020).

Modules: :mod:`~planner.sarl.actions` (the action sets), :mod:`~planner.sarl.encoding` (the robot-centric
joint state), :mod:`~planner.sarl.network` (the value network), :mod:`~planner.sarl.reward` (the
immediate reward), :mod:`~planner.sarl.checkpoint` (weights + JSON sidecar, the published model),
:mod:`~planner.sarl.policy` (the planner), :mod:`~planner.sarl.learning` (replay memory and the
value-regression trainer used by ``sumo-crowd train-sarl``).
"""
