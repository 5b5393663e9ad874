"""A vehicle-aware social force model (``reactive``), its vehicle-blind twin and constant velocity.

The family is the social force model of D. Helbing and P. Molnar ("Social force model for pedestrian
dynamics", Phys. Rev. E 51, 1995) with the vehicle term of the VCI authors: D. Yang, U. Ozguner and
K. Redmill, "Social force based microscopic modeling of vehicle-crowd interaction", IEEE Intelligent
Vehicles Symposium 2018, and "A social force based pedestrian motion model considering multi-pedestrian
interaction with a vehicle", ACM Trans. Spatial Algorithms and Systems 6(2), 2020 (their sub-goal model,
D. Yang, F. T. Johora, K. Redmill, U. Ozguner, J. P. Muller, "Sub-goal social force model for
collective pedestrian motion under vehicle influence", 2021, calibrates the same kind
of terms on CITR and DUT). As in their work, the vehicle acts on each pedestrian as one more social
force beside the goal attraction and the pedestrians' mutual repulsion; here it is a repulsion from the
vehicle's footprint that reaches further ahead of a moving vehicle and turns people sideways out of its
path (scaled by the vehicle's speed, weaker behind it), plus an anticipation term away from the predicted
closest approach (:func:`forces.ttc_term`), and the parameters are calibrated on real trajectories (``sumo-crowd fit-crowd``). This is our own formulation and code (forces in
:mod:`sumo_crowd.crowd.forces`), not a reproduction of their equations.

Each step: ``v' = v_d + (v - v_d) exp(-dt / tau) + dt * F`` (the driving term relaxed exactly towards
the desired velocity ``v_d``, so the step is stable at any dt; the interaction forces ``F`` by explicit
Euler), the speed capped at ``min(MAX_STEP_SPEED,
max(speed_ratio * v0, 1 m/s))``, ``x' = x + dt v'``, then the hard limits of
:mod:`sumo_crowd.crowd.constraints`; the returned velocity is the step's displacement over dt.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np

from sumo_crowd.crowd import compiled_step, forces
from sumo_crowd.crowd.base import MAX_STEP_SPEED, CrowdModel, CrowdState, Scene
from sumo_crowd.crowd.constraints import enforce

PARAMS_FILE = Path(__file__).with_name("params.json")
"""The fitted parameters shipped with the package (written by ``sumo-crowd fit-crowd``)."""


@dataclass(frozen=True)
class SocialForceParams:
    """Parameters of :class:`SocialForce` (units: s, m, m/s^2; the fitted ones first)."""

    tau: float = 0.5
    """Relaxation time towards the desired velocity (s)."""
    ped_strength: float = 2.0
    ped_range: float = 0.3
    ped_anisotropy: float = 0.3
    veh_strength: float = 3.0
    veh_range: float = 1.0
    veh_ahead: float = 0.3
    """s/m: distances ahead of a vehicle moving at v count as divided by (1 + veh_ahead * v)."""
    veh_lateral: float = 0.5
    veh_clear: bool = True
    """Hard limit: no step ends inside a vehicle body (within the body radius of it); off: A/B."""
    veh_yield: float = 0.0
    """Share of the desired speed given up next to a vehicle (times ``forces.vehicle_nearness``): people
    hold back for a car as well as step aside (0: off)."""
    veh_v50: float = 0.0
    """m/s: the vehicle force scaled by v / (v + veh_v50) at vehicle speed v (0: off)."""
    veh_behind: float = 1.0
    """Share of the vehicle force on pedestrians behind its rear bumper (1: all of it)."""
    veh_rest: float = 0.0
    """Share of the vehicle force a stopped vehicle keeps under the speed gate (``veh_v50``): its body
    repels like an obstacle at any speed (0: a stopped vehicle repels no one)."""
    ttc_strength: float = 0.0
    """m/s^2: anticipation, repulsion from the predicted closest approach to a vehicle
    (:func:`forces.ttc_term`, its range ``veh_range``; 0: off)."""
    ttc_horizon: float = 1.0
    """s: the anticipation term's time scale (exp(-t*/horizon))."""
    wall_strength: float = 3.0
    wall_range: float = 0.2
    speed_ratio: float = 1.3
    """Speed cap as a multiple of the desired speed (at least 1 m/s, at most MAX_STEP_SPEED)."""

    FITTED = ("tau", "ped_strength", "ped_range", "ped_anisotropy", "veh_strength", "veh_range", "veh_ahead",
              "veh_lateral")

    def vector(self) -> np.ndarray:
        return np.array([getattr(self, k) for k in self.FITTED], float)

    def with_vector(self, x) -> "SocialForceParams":
        return replace(self, **{k: float(v) for k, v in zip(self.FITTED, x)})

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "SocialForceParams":
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise ValueError(f"unknown social force parameters {unknown} (known: {sorted(known)})")
        return cls(**{k: (bool(v) if isinstance(getattr(cls, k), bool) else float(v)) for k, v in d.items()})


def load_params(path: str | Path | None = None) -> SocialForceParams:
    """The parameters in a ``fit-crowd`` JSON file (default: the shipped ``params.json``; the built-in
    defaults when it is absent)."""
    p = Path(path) if path is not None else PARAMS_FILE
    if not p.is_file():
        if path is not None:
            raise ValueError(f"crowd parameter file {p} does not exist")
        return SocialForceParams()
    try:
        data = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"crowd parameter file {p} is not JSON: {exc}") from None
    return SocialForceParams.from_dict(data.get("params", data))


class SocialForce(CrowdModel):
    """``reactive`` (vehicle term on) or ``reactive-blind`` (``vehicles=False``: the same model, no
    vehicle term; vehicles are then invisible to it)."""

    def __init__(self, params: SocialForceParams | None = None, vehicles: bool = True, compiled: bool = True):
        self.params = params if params is not None else load_params()
        self.vehicles = bool(vehicles)
        self.compiled = bool(compiled)
        """Step with the numba kernels (:mod:`sumo_crowd.crowd.kernels`); False: the numpy reference."""
        self.name = "reactive" if self.vehicles else "reactive-blind"
        p = self.params
        self._prm = np.array([p.tau, p.ped_strength, p.ped_range, p.ped_anisotropy, p.veh_strength, p.veh_range,
                              p.veh_ahead, p.veh_lateral, p.veh_yield, p.wall_strength, p.wall_range, p.speed_ratio,
                              p.veh_v50, p.veh_behind, p.ttc_strength, p.ttc_horizon, p.veh_rest])

    def forces(self, state: CrowdState, scene: Scene) -> np.ndarray:
        """The interaction forces (pedestrians, vehicles, walls), without the driving term."""
        p = self.params
        heading = forces.unit(state.vel, forces.unit(state.goal - state.pos))
        f = forces.pedestrians(state.pos, heading, scene.nbr_pos, scene.nbr_valid, p.ped_strength, p.ped_range,
                                p.ped_anisotropy)
        if self.vehicles:
            f += forces.vehicles_term(state.pos, scene.vehicles, scene.veh_valid, p.veh_strength, p.veh_range,
                                      p.veh_ahead, p.veh_lateral, p.veh_v50, p.veh_behind, p.veh_rest)
            f += forces.ttc_term(state.pos, state.vel, scene.vehicles, scene.veh_valid, p.ttc_strength, p.veh_range,
                                 p.ttc_horizon)
        f += forces.walls(state.pos, scene.walkable, p.wall_strength, p.wall_range)
        return f

    def step(self, state: CrowdState, scene: Scene, dt: float) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        if self.compiled and compiled_step.compilable(scene):
            return compiled_step.step(state, scene, dt, self._prm, self.vehicles, self.vehicles and p.veh_clear)
        # the driving term relaxes exactly (v -> v_desired with time constant tau: stable at any dt), the
        # interaction forces by explicit Euler
        v_des = forces.desired_velocity(state.pos, state.goal, state.v0)
        if self.vehicles and p.veh_yield > 0:
            near = forces.vehicle_nearness(state.pos, scene.vehicles, scene.veh_valid, p.veh_range, p.veh_ahead)
            v_des = v_des * (1.0 - min(p.veh_yield, 1.0) * near)[:, None]
        vel = v_des + (state.vel - v_des) * np.exp(-dt / p.tau) + dt * self.forces(state, scene)
        cap = np.minimum(MAX_STEP_SPEED, np.maximum(p.speed_ratio * state.v0, 1.0))
        speed = np.linalg.norm(vel, axis=1)
        vel = vel * np.minimum(1.0, cap / np.maximum(speed, 1e-9))[:, None]
        new = enforce(state.pos, state.pos + dt * vel, scene, dt, vehicles=self.vehicles and p.veh_clear)
        return new, (new - state.pos) / dt


class ConstantVelocity(CrowdModel):
    """``cv``: every pedestrian keeps its velocity (no goal, no neighbours, no vehicles; only the hard
    limits)."""

    name = "cv"

    def __init__(self, compiled: bool = True):
        self.compiled = bool(compiled)

    def step(self, state: CrowdState, scene: Scene, dt: float) -> tuple[np.ndarray, np.ndarray]:
        proposed = state.pos + dt * state.vel
        if self.compiled and compiled_step.compilable(scene):
            new = compiled_step.enforce(state.pos, proposed, scene, dt)
        else:
            new = enforce(state.pos, proposed, scene, dt)
        return new, (new - state.pos) / dt


MODEL_NAMES = ("reactive", "cv", "reactive-blind")


def make_model(name: str, params: SocialForceParams | None = None) -> CrowdModel:
    """A model by its ``--model`` name."""
    if name == "reactive":
        return SocialForce(params, vehicles=True)
    if name == "reactive-blind":
        return SocialForce(params, vehicles=False)
    if name == "cv":
        return ConstantVelocity()
    raise ValueError(f"unknown crowd model {name!r} (known: {', '.join(MODEL_NAMES)})")
