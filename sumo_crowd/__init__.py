"""sumo-crowd: plan a robot vehicle's path through crowds and traffic simulated by Eclipse SUMO."""

__version__ = "0.1.0"
