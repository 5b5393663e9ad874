"""sumo-crowd: plan a robot vehicle's path through crowds and traffic simulated by Eclipse SUMO."""

__version__ = "0.1.0"

from sumo_crowd.registration import register_envs as _register_envs  # noqa: E402

_register_envs()  # gymnasium ids (sumo_crowd/registration.py): string entry points, nothing heavy imported
