"""The force terms of the vehicle-aware social force model, vectorised over pedestrians.

Pedestrians (P), their K neighbours and V vehicles: every term is one numpy expression over (P, K) or
(P, V) arrays, no Python loop per agent. Units: m, s; forces are accelerations (m/s^2).
"""

from __future__ import annotations

import numpy as np

from sumo_crowd.crowd.base import BODY_RADIUS

_EPS = 1e-9


def unit(v: np.ndarray, fallback: np.ndarray | None = None) -> np.ndarray:
    """Rows of ``v`` (..., 2) scaled to length 1 (``fallback`` rows, else zero, where ``v`` is ~0)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    out = v / np.maximum(n, _EPS)
    if fallback is not None:
        out = np.where(n > 1e-6, out, fallback)
    return out


def desired_velocity(pos, goal, v0, arrive: float = 0.5) -> np.ndarray:
    """The desired velocity towards the goal; its speed falls to zero over the last ``arrive`` m."""
    to_goal = goal - pos
    dist = np.linalg.norm(to_goal, axis=1)
    speed = v0 * np.clip(dist / arrive, 0.0, 1.0)
    return unit(to_goal) * speed[:, None]


def pedestrians(pos, heading, nbr_pos, nbr_valid, strength: float, range_: float, anisotropy: float) -> np.ndarray:
    """Helbing-Molnar circular repulsion between discs of ``BODY_RADIUS``:
    ``A exp((2R - d) / B) n`` weighted by ``lambda + (1 - lambda) (1 + cos phi) / 2`` (phi: angle between
    the pedestrian's heading and the direction to the neighbour; people react less to those behind)."""
    if nbr_pos.shape[1] == 0:
        return np.zeros_like(pos)
    diff = pos[:, None, :] - nbr_pos  # (P, K, 2), neighbour -> pedestrian
    d = np.linalg.norm(diff, axis=2)
    n = diff / np.maximum(d, _EPS)[..., None]
    cos_phi = -(n * heading[:, None, :]).sum(axis=2)
    w = anisotropy + (1.0 - anisotropy) * 0.5 * (1.0 + cos_phi)
    mag = np.where(nbr_valid, strength * np.exp((2.0 * BODY_RADIUS - d) / range_) * w, 0.0)
    return (mag[..., None] * n).sum(axis=1)


def vehicle_frame(pos, vehicles):
    """The pedestrians' positions in each vehicle's frame: -> (lon, lat, cos h, sin h), each (P, V)."""
    c, s = np.cos(vehicles[..., 2]), np.sin(vehicles[..., 2])
    rx = pos[:, None, 0] - vehicles[..., 0]
    ry = pos[:, None, 1] - vehicles[..., 1]
    return rx * c + ry * s, -rx * s + ry * c, c, s


def vehicle_distance(pos, vehicles) -> np.ndarray:
    """(P, V) distance (m) from each pedestrian centre to each vehicle's footprint rectangle (0 inside)."""
    lon, lat, _, _ = vehicle_frame(pos, vehicles)
    dx = np.maximum(np.abs(lon) - 0.5 * vehicles[..., 4], 0.0)
    dy = np.maximum(np.abs(lat) - 0.5 * vehicles[..., 5], 0.0)
    return np.hypot(dx, dy)


def speed_gate(speed, v50: float, rest: float = 0.0):
    """The vehicle force's share at vehicle speed ``speed``: ``rest + (1 - rest) v / (v + v50)`` (1 where
    ``v50`` is 0: off). ``rest`` is the share a stopped vehicle keeps: its body is an obstacle whatever
    its speed (0: a parked car repels no one, only the hard limit holds people off its body)."""
    if v50 <= 0:
        return 1.0
    return rest + (1.0 - rest) * speed / (speed + v50)


def vehicles_term(pos, vehicles, veh_valid, strength: float, range_: float, ahead: float,
                  lateral: float, v50: float = 0.0, behind: float = 1.0, rest: float = 0.0) -> np.ndarray:
    """Repulsion from vehicle footprints, stronger ahead of a moving vehicle and pushing sideways out of
    its path (after the vehicle term of D. Yang, U. Ozguner, K. Redmill, IEEE IV 2018; see
    :mod:`sumo_crowd.crowd.social_force`).

    In the vehicle's frame (lon along its heading, lat to its left) the distance to the rectangle is
    (dx, dy); ahead of the front bumper dx is divided by ``1 + ahead * speed`` (``ahead`` s/m: a fast
    vehicle is "closer" than it looks), and the force ``A exp(-d_eff / B)`` points away from the nearest
    point of the body, plus ``lateral`` times the sideways unit vector out of the vehicle's path for
    pedestrians ahead of its rear bumper (people step aside rather than run ahead of a car). The force
    is scaled by :func:`speed_gate` (``v50``, ``rest``) and by ``behind`` for pedestrians behind the rear bumper
    (a car driving away threatens no one); the defaults leave both off.
    """
    if vehicles.shape[1] == 0:
        return np.zeros_like(pos)
    lon, lat, c, s = vehicle_frame(pos, vehicles)
    half_l, half_w = 0.5 * vehicles[..., 4], 0.5 * vehicles[..., 5]
    speed = np.maximum(vehicles[..., 3], 0.0)
    front = lon - half_l
    dx = np.where(front > 0, front, np.maximum(-half_l - lon, 0.0))  # geometric, >= 0
    sx = np.where(front > 0, 1.0, np.where(lon < -half_l, -1.0, 0.0))
    dy = np.maximum(np.abs(lat) - half_w, 0.0)
    side = np.where(lat >= 0, 1.0, -1.0)
    dx_eff = np.where(front > 0, front / (1.0 + ahead * speed), dx)
    d_eff = np.hypot(dx_eff, dy)
    # direction in the vehicle frame: away from the nearest body point; inside the body: sideways
    d_geo = np.hypot(dx, dy)
    inside = d_geo < 1e-6
    nx = np.where(inside, 0.0, sx * dx / np.maximum(d_geo, _EPS))
    ny = np.where(inside, side, side * dy / np.maximum(d_geo, _EPS))
    ny = ny + lateral * side * (lon > -half_l)
    norm = np.maximum(np.hypot(nx, ny), _EPS)
    gain = speed_gate(speed, v50, rest) * np.where(lon < -half_l, behind, 1.0)
    mag = np.where(veh_valid, strength * gain * np.exp(-d_eff / range_), 0.0) / norm
    fx_v, fy_v = mag * nx, mag * ny  # vehicle frame -> world
    fx = fx_v * c - fy_v * s
    fy = fx_v * s + fy_v * c
    return np.stack([fx.sum(axis=1), fy.sum(axis=1)], axis=1)


def ttc_term(pos, vel, vehicles, veh_valid, strength: float, range_: float, horizon: float) -> np.ndarray:
    """Anticipation: repulsion from where each pedestrian will be nearest a vehicle if both keep their
    velocities. With r the pedestrian's position relative to the vehicle centre and u its velocity
    relative to the vehicle's, the closest approach comes at ``t* = -r.u / |u|^2`` (only when it lies
    ahead, t* > 0; at most 3 horizons), at the relative position ``q = r + u t*``; the force is
    ``A exp(-t* / horizon) exp(-d(q) / B)`` (d: distance from q to the footprint) along the direction
    from the footprint's nearest point to q (sideways where q lies inside)."""
    if vehicles.shape[1] == 0 or strength <= 0:
        return np.zeros_like(pos)
    c, s = np.cos(vehicles[..., 2]), np.sin(vehicles[..., 2])
    rx, ry = pos[:, None, 0] - vehicles[..., 0], pos[:, None, 1] - vehicles[..., 1]
    ux = vel[:, None, 0] - vehicles[..., 3] * c
    uy = vel[:, None, 1] - vehicles[..., 3] * s
    uu = ux * ux + uy * uy
    t = np.minimum(-(rx * ux + ry * uy) / np.maximum(uu, _EPS), 3.0 * horizon)
    qx, qy = rx + ux * t, ry + uy * t
    lon, lat = qx * c + qy * s, -qx * s + qy * c
    dx = np.maximum(np.abs(lon) - 0.5 * vehicles[..., 4], 0.0)
    dy = np.maximum(np.abs(lat) - 0.5 * vehicles[..., 5], 0.0)
    d = np.hypot(dx, dy)
    side = np.where(lat >= 0, 1.0, -1.0)
    inside = d < 1e-6
    nx = np.where(inside, 0.0, np.sign(lon) * dx / np.maximum(d, _EPS))
    ny = np.where(inside, side, side * dy / np.maximum(d, _EPS))
    mag = np.where(veh_valid & (t > 0) & (uu > _EPS), strength * np.exp(-np.maximum(t, 0.0) / horizon) * np.exp(-d / range_),
                   0.0)
    fx = mag * (nx * c - ny * s)
    fy = mag * (nx * s + ny * c)
    return np.stack([fx.sum(axis=1), fy.sum(axis=1)], axis=1)


def vehicle_nearness(pos, vehicles, veh_valid, range_: float, ahead: float) -> np.ndarray:
    """(P,) ``max_v exp(-d_eff / B)`` in [0, 1]: how close the nearest vehicle is, with distances ahead of a
    moving vehicle shortened as in :func:`vehicles_term` (1: touching)."""
    if vehicles.shape[1] == 0:
        return np.zeros(len(pos))
    lon, lat, _, _ = vehicle_frame(pos, vehicles)
    half_l, half_w = 0.5 * vehicles[..., 4], 0.5 * vehicles[..., 5]
    front = lon - half_l
    dx = np.where(front > 0, front / (1.0 + ahead * np.maximum(vehicles[..., 3], 0.0)),
                  np.maximum(-half_l - lon, 0.0))
    d_eff = np.hypot(dx, np.maximum(np.abs(lat) - half_w, 0.0))
    return np.where(veh_valid, np.exp(-d_eff / range_), 0.0).max(axis=1)


def walls(pos, walkable, strength: float, range_: float) -> np.ndarray:
    """``A exp(-c / B)`` along the clearance gradient (inwards) of the walkable area; zero without one."""
    if walkable is None or not len(pos):
        return np.zeros_like(pos)
    c = np.maximum(walkable.clearance_at(pos), 0.0)
    g = unit(np.asarray(walkable.gradient_at(pos), dtype=float))
    return (strength * np.exp(-c / range_))[:, None] * g
