"""Gymnasium ids of the project's environments, registered when ``sumo_crowd`` is imported.

``import sumo_crowd`` registers every id below (as ``import highway_env`` does), so both
``gym.make("sumo_crowd/Crosswalk-v0")`` after the import and gymnasium 1.x's
``gym.make("sumo_crowd:sumo_crowd/Crosswalk-v0")`` work. Registration is cheap: entry points are
``"module:Class"`` strings, so no simulator (libsumo, highway-env) or torch is imported until an env is
made. A new world adds its rows to :data:`ENVS`.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class EnvEntry:
    id: str
    entry_point: str
    kwargs: dict = field(default_factory=dict)


SUMO_ENV = "sumo_crowd.env:SumoCrowdEnv"

ENVS: tuple[EnvEntry, ...] = (
    EnvEntry("sumo_crowd/SharedSpace-v0", SUMO_ENV, {"scenario": "shared_space"}),
    EnvEntry("sumo_crowd/Crosswalk-v0", SUMO_ENV, {"scenario": "crosswalk"}),
    EnvEntry("sumo_crowd/OncomingGroup-v0", SUMO_ENV, {"scenario": "oncoming_group"}),
    EnvEntry("sumo_crowd/CircleCrossing-v0", SUMO_ENV, {"scenario": "circle_crossing"}),
    EnvEntry("sumo_crowd/MixedTraffic-v0", SUMO_ENV, {"scenario": "mixed_traffic"}),
    # the ORCA world (needs the ``orca`` extra to run; the paper's CrowdNav testbed), same env class
    EnvEntry("sumo_crowd/OrcaMixed-v0", SUMO_ENV, {"scenario": "orca_mixed"}),
    EnvEntry("sumo_crowd/OrcaMixedBlind-v0", SUMO_ENV, {"scenario": "orca_mixed_blind"}),
    EnvEntry("sumo_crowd/OrcaCircle-v0", SUMO_ENV, {"scenario": "orca_circle"}),
    EnvEntry("sumo_crowd/OrcaOncomingGroup-v0", SUMO_ENV, {"scenario": "orca_oncoming_group"}),
)


def register_envs() -> None:
    """Register every entry of :data:`ENVS` with gymnasium (idempotent; a no-op without gymnasium)."""
    try:
        import gymnasium as gym
    except ImportError:  # the envs need gymnasium anyway; the rest of the package does not
        return
    for entry in ENVS:
        if entry.id not in gym.registry:
            gym.register(id=entry.id, entry_point=entry.entry_point, kwargs=dict(entry.kwargs))
