"""Compiled (numba) social force step: the forces of :mod:`sumo_crowd.crowd.forces` and the hard limits
of :mod:`sumo_crowd.crowd.constraints` in one call, one loop over pedestrians per stage (called through
:mod:`sumo_crowd.crowd.compiled_step`).

The numpy version costs ~3 ms per step whatever the crowd size (some 150 small array operations); this
one follows it expression for expression, stage for stage in the same order (forces, relaxation, speed
cap, clamp, vehicle clearance, walls, separation sweeps, clamp, walls, reverting violators), so both
give the same positions to rounding (``tests/crowd/test_kernels.py``). Square roots are ``sqrt(x*x +
y*y)`` where numpy takes a norm, ``hypot`` where it takes ``np.hypot``.

Argument conventions: float64 / int64 / bool C-contiguous arrays; vehicles (VP, V, 6) with VP = 1 (the
same vehicles for everyone) or P; ``nbr_index`` (P, K) is -1 where the neighbour is replayed; the
walkable area as :meth:`planner.road.drivable.DrivableMap.raster` gives it (``has_walk`` False: open space).
"""

from __future__ import annotations

import math

import numpy as np

from planner.compiled import jit
from sumo_crowd.crowd.base import MAX_STEP_SPEED

_EPS = 1e-9


@jit
def _clear(flat, nx, ny, ox, oy, inv, x, y):
    """Bilinear clearance at (x, y) (:meth:`DrivableMap.clearance_at`). The same lines as
    ``planner.road.drivable_kernels._bilinear_one`` on purpose: a kernel calls only kernels of its own module
    (:mod:`planner.compiled`: numba checks a cached kernel against its own file only)."""
    fx = min(max((x - ox) * inv, 0.0), nx - 1.000001)
    fy = min(max((y - oy) * inv, 0.0), ny - 1.000001)
    j = int(fx)
    i = int(fy)
    tx = fx - j
    ty = fy - i
    k = i * nx + j
    c00, c01 = flat[k], flat[k + 1]
    c10, c11 = flat[k + nx], flat[k + nx + 1]
    top = c00 + (c01 - c00) * tx
    return top + (c10 + (c11 - c10) * tx - top) * ty


@jit
def _grad_unit(flat, nx, ny, ox, oy, inv, x, y):
    """The clearance gradient (central differences over one cell) scaled to length 1."""
    h = 1.0 / inv
    gx = (_clear(flat, nx, ny, ox, oy, inv, x + h, y) - _clear(flat, nx, ny, ox, oy, inv, x - h, y)) / (2 * h)
    gy = (_clear(flat, nx, ny, ox, oy, inv, x, y + h) - _clear(flat, nx, ny, ox, oy, inv, x, y - h)) / (2 * h)
    n = max(math.sqrt(gx * gx + gy * gy), _EPS)
    return gx / n, gy / n


@jit
def _veh_dist(x, y, row):
    """Distance from (x, y) to a vehicle row's footprint rectangle (0 inside)."""
    c, s = math.cos(row[2]), math.sin(row[2])
    rx, ry = x - row[0], y - row[1]
    lon, lat = rx * c + ry * s, -rx * s + ry * c
    return math.hypot(max(abs(lon) - 0.5 * row[4], 0.0), max(abs(lat) - 0.5 * row[5], 0.0))


@jit
def _gap(x, y, i, veh, veh_valid):
    """Distance from (x, y) to the nearest valid vehicle body of pedestrian i's row (inf: none)."""
    r = 0 if veh.shape[0] == 1 else i
    g = np.inf
    for v in range(veh.shape[1]):
        if veh_valid[r, v]:
            g = min(g, _veh_dist(x, y, veh[r, v]))
    return g


@jit
def _vehicle_force(x, y, row, strength, range_, ahead, lateral, v50, behind, rest):
    """(fx, fy) of one vehicle (:func:`sumo_crowd.crowd.forces.vehicles_term`)."""
    c, s = math.cos(row[2]), math.sin(row[2])
    rx, ry = x - row[0], y - row[1]
    lon, lat = rx * c + ry * s, -rx * s + ry * c
    half_l, half_w = 0.5 * row[4], 0.5 * row[5]
    speed = max(row[3], 0.0)
    front = lon - half_l
    if front > 0:
        dx, sx, dx_eff = front, 1.0, front / (1.0 + ahead * speed)
    else:
        dx = max(-half_l - lon, 0.0)
        sx = -1.0 if lon < -half_l else 0.0
        dx_eff = dx
    dy = max(abs(lat) - half_w, 0.0)
    side = 1.0 if lat >= 0 else -1.0
    d_eff = math.hypot(dx_eff, dy)
    d_geo = math.hypot(dx, dy)
    if d_geo < 1e-6:
        nx_, ny_ = 0.0, side
    else:
        nx_, ny_ = sx * dx / max(d_geo, _EPS), side * dy / max(d_geo, _EPS)
    if lon > -half_l:
        ny_ = ny_ + lateral * side
    gain = (rest + (1.0 - rest) * speed / (speed + v50) if v50 > 0 else 1.0) * (behind if lon < -half_l else 1.0)
    mag = strength * gain * math.exp(-d_eff / range_) / max(math.hypot(nx_, ny_), _EPS)
    fxv, fyv = mag * nx_, mag * ny_
    return fxv * c - fyv * s, fxv * s + fyv * c


@jit
def _ttc_force(x, y, vx, vy, row, strength, range_, horizon):
    """(fx, fy) of :func:`sumo_crowd.crowd.forces.ttc_term` for one vehicle."""
    c, s = math.cos(row[2]), math.sin(row[2])
    rx, ry = x - row[0], y - row[1]
    ux, uy = vx - row[3] * c, vy - row[3] * s
    uu = ux * ux + uy * uy
    t = min(-(rx * ux + ry * uy) / max(uu, _EPS), 3.0 * horizon)
    if not (t > 0 and uu > _EPS):
        return 0.0, 0.0
    qx, qy = rx + ux * t, ry + uy * t
    lon, lat = qx * c + qy * s, -qx * s + qy * c
    dx = max(abs(lon) - 0.5 * row[4], 0.0)
    dy = max(abs(lat) - 0.5 * row[5], 0.0)
    d = math.hypot(dx, dy)
    side = 1.0 if lat >= 0 else -1.0
    if d < 1e-6:
        nx_, ny_ = 0.0, side
    else:
        sg = 1.0 if lon > 0 else (-1.0 if lon < 0 else 0.0)
        nx_, ny_ = sg * dx / max(d, _EPS), side * dy / max(d, _EPS)
    mag = strength * math.exp(-t / horizon) * math.exp(-d / range_)
    return mag * (nx_ * c - ny_ * s), mag * (nx_ * s + ny_ * c)


@jit
def _nearness(x, y, i, veh, veh_valid, range_, ahead):
    """:func:`sumo_crowd.crowd.forces.vehicle_nearness` of one pedestrian."""
    r = 0 if veh.shape[0] == 1 else i
    best = 0.0
    for v in range(veh.shape[1]):
        if not veh_valid[r, v]:
            continue
        row = veh[r, v]
        c, s = math.cos(row[2]), math.sin(row[2])
        rx, ry = x - row[0], y - row[1]
        lon, lat = rx * c + ry * s, -rx * s + ry * c
        half_l = 0.5 * row[4]
        front = lon - half_l
        dx = front / (1.0 + ahead * max(row[3], 0.0)) if front > 0 else max(-half_l - lon, 0.0)
        best = max(best, math.exp(-math.hypot(dx, max(abs(lat) - 0.5 * row[5], 0.0)) / range_))
    return best


@jit
def _clamp(old, new, dt):
    lim = MAX_STEP_SPEED * dt * (1.0 - 1e-6)
    for i in range(new.shape[0]):
        dx, dy = new[i, 0] - old[i, 0], new[i, 1] - old[i, 1]
        n = math.sqrt(dx * dx + dy * dy)
        sc = lim / max(n, _EPS) if n > lim else 1.0
        new[i, 0] = old[i, 0] + dx * sc
        new[i, 1] = old[i, 1] + dy * sc


@jit
def _outside(flat, nx, ny, ox, oy, inv, old, new, i):
    if _clear(flat, nx, ny, ox, oy, inv, old[i, 0], old[i, 1]) < 0.0:
        return False
    if _clear(flat, nx, ny, ox, oy, inv, new[i, 0], new[i, 1]) < 0.0:
        return True
    return _clear(flat, nx, ny, ox, oy, inv, 0.5 * (old[i, 0] + new[i, 0]), 0.5 * (old[i, 1] + new[i, 1])) < 0.0


@jit
def _keep_inside(flat, nx, ny, ox, oy, inv, old, new, dt):
    p = new.shape[0]
    bad = np.zeros(p, np.bool_)
    for _ in range(2):
        anyb = False
        for i in range(p):
            bad[i] = _outside(flat, nx, ny, ox, oy, inv, old, new, i)
            anyb = anyb or bad[i]
        if not anyb:
            break
        for i in range(p):
            if bad[i]:
                gx, gy = _grad_unit(flat, nx, ny, ox, oy, inv, new[i, 0], new[i, 1])
                m = max(-_clear(flat, nx, ny, ox, oy, inv, new[i, 0], new[i, 1]), 0.0) + 0.05
                new[i, 0] += m * gx
                new[i, 1] += m * gy
        _clamp(old, new, dt)


@jit
def _nbr_next(nbr_pos, nbr_vel, nbr_index, new, i, k, dt):
    j = nbr_index[i, k]
    if j >= 0:
        return new[j, 0], new[j, 1]
    return nbr_pos[i, k, 0] + dt * nbr_vel[i, k, 0], nbr_pos[i, k, 1] + dt * nbr_vel[i, k, 1]


@jit
def _separate(new, nbr_pos, nbr_vel, nbr_valid, nbr_index, share_on, dt, radius, target, sweeps):
    p, kn = nbr_valid.shape
    nxt = new.copy()
    for _ in range(sweeps):
        anyx = False
        for i in range(p):
            px, py = 0.0, 0.0
            for k in range(kn):
                if not nbr_valid[i, k]:
                    continue
                qx, qy = _nbr_next(nbr_pos, nbr_vel, nbr_index, new, i, k, dt)
                dx, dy = new[i, 0] - qx, new[i, 1] - qy
                d = math.sqrt(dx * dx + dy * dy)
                excess = 2.0 * radius - target - d
                if excess > 0:
                    anyx = True
                    push = excess * (0.5 if share_on and nbr_index[i, k] >= 0 else 1.0)
                    px += push * dx / max(d, _EPS)
                    py += push * dy / max(d, _EPS)
            nxt[i, 0] = new[i, 0] + px
            nxt[i, 1] = new[i, 1] + py
        if not anyx:
            break
        new[:, :] = nxt


@jit
def _clear_of_vehicles(old, new, veh, veh_valid, dt, radius):
    """Steps ending within ``radius`` of a vehicle body (moved on one step) pushed back out."""
    p = new.shape[0]
    bad = np.zeros(p, np.bool_)
    gap = np.empty(p)
    h = 1e-3
    for _ in range(2):
        anyb = False
        for i in range(p):
            gap[i] = _gap(new[i, 0], new[i, 1], i, veh, veh_valid)
            bad[i] = gap[i] < radius
            anyb = anyb or bad[i]
        if not anyb:
            break
        for i in range(p):
            if bad[i]:
                gx = (_gap(new[i, 0] + h, new[i, 1], i, veh, veh_valid) - gap[i]) / h
                gy = (_gap(new[i, 0], new[i, 1] + h, i, veh, veh_valid) - gap[i]) / h
                n = max(math.sqrt(gx * gx + gy * gy), _EPS)
                m = radius + 0.02 - gap[i]
                new[i, 0] += m * gx / n
                new[i, 1] += m * gy / n
        _clamp(old, new, dt)


@jit
def _violations(old, new, nbr_pos, nbr_vel, nbr_valid, nbr_index, veh, veh_valid, g_old, vehicles, flat, nx, ny,
                ox, oy, inv, has_walk, dt, radius, max_overlap, bad):
    p, kn = nbr_valid.shape
    lim = MAX_STEP_SPEED * dt
    for i in range(p):
        dx, dy = new[i, 0] - old[i, 0], new[i, 1] - old[i, 1]
        bad[i] = math.sqrt(dx * dx + dy * dy) > lim
    for i in range(p):
        if vehicles:
            g = _gap(new[i, 0], new[i, 1], i, veh, veh_valid)
            if g < radius and g < g_old[i] - 1e-9:
                bad[i] = True
        if has_walk and _outside(flat, nx, ny, ox, oy, inv, old, new, i):
            bad[i] = True
        for k in range(kn):
            if not nbr_valid[i, k]:
                continue
            bx, by = old[i, 0] - nbr_pos[i, k, 0], old[i, 1] - nbr_pos[i, k, 1]
            before = 2.0 * radius - math.sqrt(bx * bx + by * by)
            qx, qy = _nbr_next(nbr_pos, nbr_vel, nbr_index, new, i, k, dt)
            ax, ay = new[i, 0] - qx, new[i, 1] - qy
            after = 2.0 * radius - math.sqrt(ax * ax + ay * ay)
            if after > max_overlap and after > before + 1e-9:
                bad[i] = True
                if nbr_index[i, k] >= 0:
                    bad[nbr_index[i, k]] = True
    anyb = False
    for i in range(p):
        bad[i] = bad[i] and (new[i, 0] != old[i, 0] or new[i, 1] != old[i, 1])
        anyb = anyb or bad[i]
    return anyb


@jit
def _bodies(veh, veh_valid, dt):
    """:func:`sumo_crowd.crowd.constraints.vehicle_bodies` (the same operations in the same order)."""
    p, v = veh_valid.shape
    out = np.empty((p, 2 * v, 6))
    valid = np.empty((p, 2 * v), np.bool_)
    for i in range(p):
        for j in range(v):
            out[i, j, :] = veh[i, j, :]
            out[i, v + j, :] = veh[i, j, :]
            step = dt * veh[i, j, 3]
            out[i, v + j, 0] += step * math.cos(veh[i, j, 2])
            out[i, v + j, 1] += step * math.sin(veh[i, j, 2])
            valid[i, j] = valid[i, v + j] = veh_valid[i, j]
    return out, valid


@jit
def enforce_kernel(old, proposed, nbr_pos, nbr_vel, nbr_valid, nbr_index, share_on, vehicles_now, valid_now,
                   vehicles, flat, nx, ny, ox, oy, inv, has_walk, dt, radius, max_overlap, target, sweeps):
    """:func:`sumo_crowd.crowd.constraints.enforce`: -> the new positions (P, 2). The bodies to keep
    clear of are the vehicles now and one step on (:func:`_bodies`)."""
    veh, veh_valid = _bodies(vehicles_now, valid_now, dt)
    p = old.shape[0]
    new = proposed.copy()
    _clamp(old, new, dt)
    vehicles = vehicles and veh.shape[1] > 0 and p > 0
    if vehicles:
        _clear_of_vehicles(old, new, veh, veh_valid, dt, radius)
    if has_walk:
        _keep_inside(flat, nx, ny, ox, oy, inv, old, new, dt)
    if nbr_valid.shape[1] > 0 and p > 0:
        _separate(new, nbr_pos, nbr_vel, nbr_valid, nbr_index, share_on, dt, radius, target, sweeps)
    _clamp(old, new, dt)
    if has_walk:
        _keep_inside(flat, nx, ny, ox, oy, inv, old, new, dt)
    g_old = np.empty(p)
    if vehicles:
        for i in range(p):
            g_old[i] = _gap(old[i, 0], old[i, 1], i, veh, veh_valid)
    bad = np.zeros(p, np.bool_)
    for _ in range(p + 1):
        if not _violations(old, new, nbr_pos, nbr_vel, nbr_valid, nbr_index, veh, veh_valid, g_old, vehicles,
                           flat, nx, ny, ox, oy, inv, has_walk, dt, radius, max_overlap, bad):
            break
        for i in range(p):
            if bad[i]:
                new[i, 0] = old[i, 0]
                new[i, 1] = old[i, 1]
    return new


@jit
def proposal_kernel(pos, vel, goal, v0, nbr_pos, nbr_valid, veh, veh_valid, vehicles, flat, nx, ny, ox, oy, inv,
                    has_walk, prm, dt, radius):
    """The social force step before the limits (:meth:`SocialForce.step`): -> proposed positions (P, 2).
    ``prm``: tau, ped_strength, ped_range, ped_anisotropy, veh_strength, veh_range, veh_ahead,
    veh_lateral, veh_yield, wall_strength, wall_range, speed_ratio, veh_v50, veh_behind, ttc_strength, ttc_horizon,
    veh_rest."""
    tau, a_p, b_p, lam, a_v, b_v, ahead, lateral, yld, a_w, b_w, ratio = (
        prm[0], prm[1], prm[2], prm[3], prm[4], prm[5], prm[6], prm[7], prm[8], prm[9], prm[10], prm[11])
    v50, behind, a_t, h_t, rest = prm[12], prm[13], prm[14], prm[15], prm[16]
    p, kn = nbr_valid.shape
    out = np.empty((p, 2))
    relax = math.exp(-dt / tau)
    for i in range(p):
        x, y = pos[i, 0], pos[i, 1]
        tx, ty = goal[i, 0] - x, goal[i, 1] - y
        dist = math.sqrt(tx * tx + ty * ty)
        ux, uy = tx / max(dist, _EPS), ty / max(dist, _EPS)
        vn = math.sqrt(vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1])
        if vn > 1e-6:
            hx, hy = vel[i, 0] / max(vn, _EPS), vel[i, 1] / max(vn, _EPS)
        else:
            hx, hy = ux, uy
        fx, fy = 0.0, 0.0
        for k in range(kn):
            if not nbr_valid[i, k]:
                continue
            dx, dy = x - nbr_pos[i, k, 0], y - nbr_pos[i, k, 1]
            d = math.sqrt(dx * dx + dy * dy)
            nx_, ny_ = dx / max(d, _EPS), dy / max(d, _EPS)
            w = lam + (1.0 - lam) * 0.5 * (1.0 - (nx_ * hx + ny_ * hy))
            mag = a_p * math.exp((2.0 * radius - d) / b_p) * w
            fx += mag * nx_
            fy += mag * ny_
        r = 0 if veh.shape[0] == 1 else i
        if vehicles:
            for v in range(veh.shape[1]):
                if veh_valid[r, v]:
                    gx, gy = _vehicle_force(x, y, veh[r, v], a_v, b_v, ahead, lateral, v50, behind, rest)
                    fx += gx
                    fy += gy
            if a_t > 0:
                for v in range(veh.shape[1]):
                    if veh_valid[r, v]:
                        gx, gy = _ttc_force(x, y, vel[i, 0], vel[i, 1], veh[r, v], a_t, b_v, h_t)
                        fx += gx
                        fy += gy
        if has_walk:
            c = max(_clear(flat, nx, ny, ox, oy, inv, x, y), 0.0)
            gx, gy = _grad_unit(flat, nx, ny, ox, oy, inv, x, y)
            m = a_w * math.exp(-c / b_w)
            fx += m * gx
            fy += m * gy
        sp = v0[i] * min(max(dist / 0.5, 0.0), 1.0)
        if vehicles and yld > 0:
            sp = sp * (1.0 - min(yld, 1.0) * _nearness(x, y, i, veh, veh_valid, b_v, ahead))
        dvx, dvy = ux * sp, uy * sp
        nvx = dvx + (vel[i, 0] - dvx) * relax + dt * fx
        nvy = dvy + (vel[i, 1] - dvy) * relax + dt * fy
        cap = min(MAX_STEP_SPEED, max(ratio * v0[i], 1.0))
        s = math.sqrt(nvx * nvx + nvy * nvy)
        sc = min(1.0, cap / max(s, 1e-9))
        out[i, 0] = x + dt * (nvx * sc)
        out[i, 1] = y + dt * (nvy * sc)
    return out


@jit
def step_kernel(pos, vel, goal, v0, nbr_pos, nbr_vel, nbr_valid, nbr_index, share_on, veh, veh_valid, vehicles, clear,
                flat, nx, ny, ox, oy, inv, has_walk, prm, dt, radius, max_overlap, target, sweeps):
    """The whole step in one call: :func:`proposal_kernel`, then :func:`enforce_kernel` (``clear``: its
    vehicle limit) -> (new positions (P, 2), velocities: the displacement over dt)."""
    proposed = proposal_kernel(pos, vel, goal, v0, nbr_pos, nbr_valid, veh, veh_valid, vehicles, flat, nx, ny, ox, oy,
                               inv, has_walk, prm, dt, radius)
    new = enforce_kernel(pos, proposed, nbr_pos, nbr_vel, nbr_valid, nbr_index, share_on, veh, veh_valid, clear, flat,
                         nx, ny, ox, oy, inv, has_walk, dt, radius, max_overlap, target, sweeps)
    return new, (new - pos) / dt
