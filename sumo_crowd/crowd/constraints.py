"""The hard limits every crowd model's step obeys, applied after the model proposes new positions.

1. **Speed**: the step's displacement is at most ``MAX_STEP_SPEED * dt`` (scaled back along its
   direction).
2. **Walls**: a pedestrian that would leave the walkable area (clearance < 0 where it was inside) is
   slid back along the clearance gradient; the step's midpoint is checked too, so a step cannot jump a
   thin wall.
3. **Overlap**: pedestrians closer than ``2 * BODY_RADIUS - target`` are pushed apart (a few Jacobi
   sweeps, simulated pedestrians only).

4. **Vehicles** (models that see them, ``vehicles=True``): a step ending within ``BODY_RADIUS`` of a
   vehicle body, where it is now or where it will be one step on at its speed and heading, is pushed
   back out (people keep clear of a car that brakes as of one that drives on).

Then every pedestrian whose step still breaks a limit (an overlap above ``MAX_OVERLAP`` that is also
larger than the one it had before the step, a wall, the speed) goes back to its previous position
(velocity zero), and the check repeats until none does: the previous positions were valid, so this ends
(at most P rounds) and the limits hold after every step.
"""

from __future__ import annotations

import numpy as np

from sumo_crowd.crowd.base import BODY_RADIUS, MAX_OVERLAP, MAX_STEP_SPEED, Scene
from sumo_crowd.crowd.forces import vehicle_distance

SEPARATION_SWEEPS = 3
SEPARATION_TARGET = 0.5 * MAX_OVERLAP
_EPS = 1e-9


def clamp_steps(old: np.ndarray, new: np.ndarray, dt: float, vmax: float = MAX_STEP_SPEED) -> np.ndarray:
    """``new`` moved back towards ``old`` so that no displacement exceeds ``vmax * dt`` (a hair less)."""
    d = new - old
    n = np.linalg.norm(d, axis=1)
    lim = vmax * dt * (1.0 - 1e-6)
    scale = np.where(n > lim, lim / np.maximum(n, _EPS), 1.0)
    return old + d * scale[:, None]


def _outside(walkable, old, new) -> np.ndarray:
    """Steps that end outside the walkable area, or whose midpoint is, where they began inside."""
    c_old = walkable.clearance_at(old)
    c_new = walkable.clearance_at(new)
    c_mid = walkable.clearance_at(0.5 * (old + new))
    return (c_old >= 0.0) & ((c_new < 0.0) | (c_mid < 0.0))


def keep_inside(walkable, old: np.ndarray, new: np.ndarray, dt: float) -> np.ndarray:
    """Slide steps that leave the walkable area back inside along the clearance gradient."""
    if walkable is None or not len(new):
        return new
    new = new.copy()
    for _ in range(2):
        bad = _outside(walkable, old, new)
        if not bad.any():
            break
        g = walkable.gradient_at(new[bad])
        g = g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), _EPS)
        c = walkable.clearance_at(new[bad])
        new[bad] = new[bad] + (np.maximum(-c, 0.0) + 0.05)[:, None] * g
        new = clamp_steps(old, new, dt)
    return new


def _neighbour_next(scene: Scene, new: np.ndarray, dt: float) -> np.ndarray:
    """(P, K, 2) neighbours' positions after the step: simulated ones' new rows, replayed ones moved
    on at their velocity."""
    nxt = scene.nbr_pos + dt * scene.nbr_vel
    if scene.nbr_index is not None and scene.nbr_index.size:
        sim = scene.nbr_index >= 0
        nxt = np.where(sim[..., None], new[np.maximum(scene.nbr_index, 0)], nxt)
    return nxt


def _overlaps(pos: np.ndarray, nbr: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(P, K) overlap depth of each pedestrian's disc with its neighbours' (<= 0: apart)."""
    d = np.linalg.norm(pos[:, None, :] - nbr, axis=2)
    return np.where(valid, 2.0 * BODY_RADIUS - d, -np.inf)


def separate(old: np.ndarray, new: np.ndarray, scene: Scene, dt: float) -> np.ndarray:
    """Push overlapping pedestrians apart (each takes its share of the excess over the target)."""
    if scene.nbr_pos.shape[1] == 0 or not len(new):
        return new
    new = new.copy()
    for _ in range(SEPARATION_SWEEPS):
        nbr = _neighbour_next(scene, new, dt)
        diff = new[:, None, :] - nbr
        d = np.linalg.norm(diff, axis=2)
        excess = np.where(scene.nbr_valid, 2.0 * BODY_RADIUS - SEPARATION_TARGET - d, 0.0)
        if not (excess > 0).any():
            break
        share = np.where(scene.nbr_index >= 0, 0.5, 1.0) if scene.nbr_index is not None else 1.0
        push = np.maximum(excess, 0.0) * share
        unit = diff / np.maximum(d, _EPS)[..., None]
        new = new + (push[..., None] * unit).sum(axis=1)
    return new


def vehicles_next(scene: Scene, dt: float) -> np.ndarray:
    """The scene's vehicles moved on by one step along their headings."""
    veh = scene.vehicles.copy()
    veh[..., 0] += dt * veh[..., 3] * np.cos(veh[..., 2])
    veh[..., 1] += dt * veh[..., 3] * np.sin(veh[..., 2])
    return veh


def vehicle_bodies(scene: Scene, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The bodies a step must keep clear of: each vehicle now and moved on by one step -> (veh, valid),
    (P or 1, 2V, 6) and (P or 1, 2V)."""
    return (np.concatenate([scene.vehicles, vehicles_next(scene, dt)], axis=1),
            np.concatenate([scene.veh_valid, scene.veh_valid], axis=1))


def _vehicle_gaps(pos: np.ndarray, veh: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(P,) distance from each pedestrian centre to the nearest vehicle body (inf: none)."""
    if veh.shape[1] == 0:
        return np.full(len(pos), np.inf)
    return np.where(valid, vehicle_distance(pos, veh), np.inf).min(axis=1)


def clear_of_vehicles(old: np.ndarray, new: np.ndarray, scene: Scene, dt: float) -> np.ndarray:
    """Push steps that would end inside a vehicle body (within BODY_RADIUS of it, now or one step on)
    back out, away from the body's nearest point (for models that see vehicles: people do not walk
    into a car)."""
    if scene.vehicles.shape[1] == 0 or not len(new):
        return new
    veh, valid = vehicle_bodies(scene, dt)
    for _ in range(2):
        gap = _vehicle_gaps(new, veh, valid)
        bad = gap < BODY_RADIUS
        if not bad.any():
            break
        h = 1e-3
        g = np.stack([_vehicle_gaps(new[bad] + d, veh if veh.shape[0] == 1 else veh[bad],
                                    valid if valid.shape[0] == 1 else valid[bad])
                      - gap[bad] for d in (np.array([h, 0.0]), np.array([0.0, h]))], axis=1) / h
        g = g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), _EPS)
        new = new.copy()
        new[bad] += (BODY_RADIUS + 0.02 - gap[bad])[:, None] * g
        new = clamp_steps(old, new, dt)
    return new


def enforce(old: np.ndarray, proposed: np.ndarray, scene: Scene, dt: float, vehicles: bool = False) -> np.ndarray:
    """The proposed positions made to obey every limit (see the module doc); ``vehicles``: also keep
    out of vehicle bodies (no step may end within BODY_RADIUS of one, nearer than the step began)."""
    new = clamp_steps(old, proposed, dt)
    if vehicles:
        new = clear_of_vehicles(old, new, scene, dt)
    new = keep_inside(scene.walkable, old, new, dt)
    new = separate(old, new, scene, dt)
    new = clamp_steps(old, new, dt)
    new = keep_inside(scene.walkable, old, new, dt)
    return revert_violators(old, new, scene, dt, vehicles)


def violations(old: np.ndarray, new: np.ndarray, scene: Scene, dt: float, vehicles: bool = False) -> np.ndarray:
    """(P,) bool: whose step breaks a limit (speed, wall, or a grown overlap above MAX_OVERLAP; with
    ``vehicles`` also ending inside a vehicle body, now or one step on, nearer than it began)."""
    bad = np.linalg.norm(new - old, axis=1) > MAX_STEP_SPEED * dt
    if vehicles and scene.vehicles.shape[1]:
        veh, valid = vehicle_bodies(scene, dt)
        g_new = _vehicle_gaps(new, veh, valid)
        g_old = _vehicle_gaps(old, veh, valid)
        bad |= (g_new < BODY_RADIUS) & (g_new < g_old - 1e-9)
    if scene.walkable is not None and len(new):
        bad |= _outside(scene.walkable, old, new)
    if scene.nbr_pos.shape[1]:
        before = _overlaps(old, scene.nbr_pos, scene.nbr_valid)
        after = _overlaps(new, _neighbour_next(scene, new, dt), scene.nbr_valid)
        grown = (after > MAX_OVERLAP) & (after > before + 1e-9)
        bad |= grown.any(axis=1)
        if scene.nbr_index is not None:  # the simulated partner of a grown overlap goes back too
            j = scene.nbr_index[grown]
            bad[j[j >= 0]] = True
    return bad & (new != old).any(axis=1)  # one that stayed put broke nothing (a replayed one walked in)


def revert_violators(old: np.ndarray, new: np.ndarray, scene: Scene, dt: float, vehicles: bool = False) -> np.ndarray:
    new = new.copy()
    for _ in range(len(new) + 1):
        bad = violations(old, new, scene, dt, vehicles)
        if not bad.any():
            return new
        new[bad] = old[bad]
    return new
