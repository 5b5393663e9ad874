"""Compiled (numba) scoring of new nodes: what :func:`planner.mcts.scoring.score_nodes` does after the
predictor call, in one kernel (:func:`score_kernel`): SEF1/SEF2 (:func:`planner.cost.evaluate`) over the
footprint gaps (:func:`planner.cost.footprint_gaps`, :func:`planner.safety.footprint.box_box_clearance`), the
time-to-collision cost and the braking test (:class:`planner.safety.braking.BrakingCheck`), rewards
(:class:`planner.cost.RewardScale`) and the node writes. They follow the numpy reference expression for
expression; results agree to rounding (``tests/planner/test_mcts_kernels_score.py``).

Two shortcuts keep the roll-outs cheap, neither changes what the search sees:

* **Distance bound.** A pair whose centres are farther apart than ``bound + R_robot + R_agent`` (the
  bodies' circumscribed radii) has a gap above ``bound``, so its exact gap is not computed when only
  gaps below ``bound`` matter (the social radius, a roll-out's margin).
* **Per-pair constants.** Over a roll-out both headings are fixed, so the rectangle-rectangle test's
  axes, projected radii and corner offsets are computed once per (state, vehicle) (:func:`box_pair`).
* Nodes whose mean prediction overlaps the robot get reward 0 whatever their roll-outs say, so their
  roll-outs are skipped.

Agents: ``veh`` (N,) vehicle mask, ``half`` (N, 2) a vehicle's half extents, a pedestrian's disc
radius (twice), ``a_c``/``a_s`` (N,) cosine and sine of the held heading, ``a_rad`` (N,) the radius of a
circle around the footprint; the robot: ``disc`` (its shape), ``hl``/``hw`` its half length and width.
Nothing is read from other modules' globals (numba would freeze them into the cached code, which it
checks against this file only): constants such as the pedestrian radius arrive as arguments. The
scalar settings travel in one float64 array (:func:`score_params`, indices ``P_*``) so a call types few
arguments.
"""

from __future__ import annotations

import math

import numpy as np

from planner.compiled import jit

BOX_PAIR = 28
"""Floats per (state, vehicle) of :func:`box_pair`."""

_SX = (1.0, -1.0, -1.0, 1.0)
_SY = (1.0, 1.0, -1.0, -1.0)


@jit
def point_box(lx, ly, hx, hy):
    """:func:`planner.safety.footprint.point_box_distance` of one point in the box's frame."""
    qx = abs(lx) - hx
    qy = abs(ly) - hy
    return math.hypot(max(qx, 0.0), max(qy, 0.0)) + min(max(qx, qy), 0.0)


@jit
def box_pair(h1, c1, s1, hx1, hy1, h2, c2, s2, hx2, hy2, out, row):
    """Constants of :func:`planner.safety.footprint.box_box_clearance` for two headings: ``out[row, 0:4]``,
    ``out[row, 4:8]`` the four separating axes (x, y), ``out[row, 8:12]`` the two boxes' projected radii summed per
    axis, ``out[row, 12:20]`` / ``out[row, 20:28]`` the corner offsets (x0..x3, y0..y3) of box 1 / box 2."""
    angles = (h1, h1 + np.pi / 2.0, h2, h2 + np.pi / 2.0)
    for i in range(4):
        ang = angles[i]
        out[row, i] = math.cos(ang)
        out[row, 4 + i] = math.sin(ang)
        r1 = abs(math.cos(ang - h1)) * hx1 + abs(math.sin(ang - h1)) * hy1
        r2 = abs(math.cos(ang - h2)) * hx2 + abs(math.sin(ang - h2)) * hy2
        out[row, 8 + i] = r1 + r2
    for i in range(4):
        lx, ly = _SX[i] * hx1, _SY[i] * hy1
        out[row, 12 + i] = c1 * lx - s1 * ly
        out[row, 16 + i] = s1 * lx + c1 * ly
        lx, ly = _SX[i] * hx2, _SY[i] * hy2
        out[row, 20 + i] = c2 * lx - s2 * ly
        out[row, 24 + i] = s2 * lx + c2 * ly


@jit
def box_gap(x1, y1, c1, s1, hx1, hy1, x2, y2, c2, s2, hx2, hy2, pre, row):
    """Signed clearance of two oriented rectangles with the constants ``pre[row]`` of :func:`box_pair`."""
    gap = np.inf
    for i in range(4):  # corners of box 2 in box 1's frame, and of box 1 in box 2's
        dx = (pre[row, 20 + i] + x2) - x1
        dy = (pre[row, 24 + i] + y2) - y1
        gap = min(gap, point_box(c1 * dx + s1 * dy, -s1 * dx + c1 * dy, hx1, hy1))
    for i in range(4):
        dx = (pre[row, 12 + i] + x1) - x2
        dy = (pre[row, 16 + i] + y1) - y2
        gap = min(gap, point_box(c2 * dx + s2 * dy, -s2 * dx + c2 * dy, hx2, hy2))
    dx = x2 - x1
    dy = y2 - y1
    overlap = np.inf
    for i in range(4):
        overlap = min(overlap, pre[row, 8 + i] - abs(dx * pre[row, i] + dy * pre[row, 4 + i]))
    if overlap >= 0.0:
        return min(-overlap, 0.0)
    return max(gap, 0.0)


@jit
def gap_at(px, py, rc, rs, ax, ay, n, veh, half, a_c, a_s, disc, hl, hw, pre):
    """Footprint gap (:func:`planner.cost.footprint_gaps`) between the robot at (px, py) with heading
    cosine/sine (rc, rs) and agent ``n`` at (ax, ay); ``pre[n]`` the pair's :func:`box_pair` constants
    (read for a rect robot and a vehicle only)."""
    if veh[n]:
        if disc:
            dx = px - ax
            dy = py - ay
            return point_box(a_c[n] * dx + a_s[n] * dy, -a_s[n] * dx + a_c[n] * dy, half[n, 0], half[n, 1]) - hl
        return box_gap(px, py, rc, rs, hl, hw, ax, ay, a_c[n], a_s[n], half[n, 0], half[n, 1], pre, n)
    dx = ax - px
    dy = ay - py
    if disc:
        return math.hypot(dx, dy) - hl - half[n, 0]
    return point_box(dx * rc + dy * rs, -dx * rs + dy * rc, hl, hw) - half[n, 0]


@jit
def near(px, py, ax, ay, bound):
    """Whether centres (px, py), (ax, ay) lie within ``bound`` (already including both radii)."""
    dx = ax - px
    dy = ay - py
    return dx * dx + dy * dy < bound * bound


@jit
def positions(x, y, rc, rs, travelled, mu, i, vel, n, t):
    """A roll-out's robot position (``travelled`` metres along its heading) and agent ``n``'s (at
    constant velocity) after ``t`` seconds."""
    return x + rc * travelled, y + rs * travelled, mu[i, n, 0] + vel[n, 0] * t, mu[i, n, 1] + vel[n, 1] * t


@jit
def apart(px0, py0, px1, py1, ax0, ay0, ax1, ay1, bound):
    """Whether a robot anywhere on the segment (px0, py0)-(px1, py1) and an agent anywhere on
    (ax0, ay0)-(ax1, ay1) stay more than ``bound`` apart (centres; each segment inside the disc around
    its midpoint)."""
    r = 0.5 * (math.hypot(px1 - px0, py1 - py0) + math.hypot(ax1 - ax0, ay1 - ay0))
    return not near(0.5 * (px0 + px1), 0.5 * (py0 + py1), 0.5 * (ax0 + ax1), 0.5 * (ay0 + ay1), bound + r)


@jit
def fault_gap_one(x, y, rc, rs, v, mu, i, vel, veh, half, a_c, a_s, a_rad, disc, hl, hw, r_robot, pre, dt, decel, m,
                  margin0, margin_rate, v_fault, crossing_cos):
    """:meth:`BrakingCheck.fault_gap` of one state (agents ``mu[i]`` moving at ``vel``): the smallest
    margin-reduced gap among the (step, agent) pairs that count, exact where it is negative (pairs whose
    gap cannot go below the margin are skipped: then a non-negative value, +inf when nothing counts).
    ``m`` braking + hold steps; a vehicle faster than 0.5 m/s whose velocity is off the robot's heading
    line by more than ``acos(crossing_cos)`` counts at every step (it crosses the robot's path)."""
    out = np.inf
    travel = 0.0  # the whole manoeuvre's distance
    for j in range(1, m + 1):
        travel = travel + max(v - float(j) * decel, 0.0) * dt
    t_end = float(m) * dt
    top = margin0 + margin_rate * t_end + r_robot + 1e-9
    for n in range(len(veh)):
        crossing = False
        if veh[n]:
            vs = math.hypot(vel[n, 0], vel[n, 1])
            along = abs(rc * vel[n, 0] + rs * vel[n, 1]) / max(vs, 1e-9)
            crossing = vs > 0.5 and along < crossing_cos
        if not crossing and not v > v_fault:
            continue  # the others count only while the robot drives towards them
        if apart(x, y, x + rc * travel, y + rs * travel, mu[i, n, 0], mu[i, n, 1], mu[i, n, 0] + vel[n, 0] * t_end,
                 mu[i, n, 1] + vel[n, 1] * t_end, top + a_rad[n]):
            continue
        travelled = 0.0
        for j in range(m + 1):
            speed = max(v - float(j) * decel, 0.0)
            if j > 0:
                travelled = travelled + speed * dt
            if not (crossing or speed > v_fault):
                break  # the robot slows monotonically: no later step counts either
            t = float(j) * dt
            margin = margin0 + margin_rate * t
            px, py, ax, ay = positions(x, y, rc, rs, travelled, mu, i, vel, n, t)
            if not near(px, py, ax, ay, margin + r_robot + a_rad[n] + 1e-9):
                continue
            if not crossing:
                dx = ax - px
                dy = ay - py
                dist = max(math.hypot(dx, dy), 1e-9)
                if not speed * (rc * dx + rs * dy) / dist > v_fault:
                    continue
            out = min(out, gap_at(px, py, rc, rs, ax, ay, n, veh, half, a_c, a_s, disc, hl, hw, pre) - margin)
    return out


@jit
def time_to_collision_one(x, y, rc, rs, v, mu, i, vel, veh, half, a_c, a_s, a_rad, disc, hl, hw, r_robot, pre, times,
                          horizon, margin0, margin_rate):
    """:meth:`BrakingCheck.time_to_collision` of one state (agents ``mu[i]`` moving at ``vel``):
    ``times`` (S,) the roll-out samples. Agent by agent, each up to its first contact."""
    n_s = len(times)
    t0, t1 = times[0], times[n_s - 1]
    top = margin0 + margin_rate * t1 + r_robot + 1e-9
    first = n_s
    for n in range(len(veh)):
        if apart(x + rc * (v * t0), y + rs * (v * t0), x + rc * (v * t1), y + rs * (v * t1),
                 mu[i, n, 0] + vel[n, 0] * t0, mu[i, n, 1] + vel[n, 1] * t0, mu[i, n, 0] + vel[n, 0] * t1,
                 mu[i, n, 1] + vel[n, 1] * t1, top + a_rad[n]):
            continue
        for s in range(first):
            t = times[s]
            margin = margin0 + margin_rate * t
            px, py, ax, ay = positions(x, y, rc, rs, v * t, mu, i, vel, n, t)
            if not near(px, py, ax, ay, margin + r_robot + a_rad[n] + 1e-9):
                continue
            if gap_at(px, py, rc, rs, ax, ay, n, veh, half, a_c, a_s, disc, hl, hw, pre) - margin < 0.0:
                first = s
                break
    return horizon if first == n_s else times[first] - times[0]


(P_DT, P_GOAL, P_SOCIAL, P_OVERLAP, P_D, P_MIN_GAP, P_FLOOR_ON, P_FLOOR_A, P_FLOOR_B, P_SEF2, P_ICS, P_TTC_W,
 P_ICS_TERMINAL, P_DECEL, P_MARGIN0, P_MARGIN_RATE, P_V_FAULT, P_BRAKE_STEPS, P_HORIZON, P_ROOT_COST, P_GOAL_TOL,
 P_MAX_DEPTH, P_UNSAFE, P_DISC, P_HL, P_HW, P_R_ROBOT, P_CROSSING_COS) = range(28)
N_PARAMS = 28


def score_params(spec, weights, sef, braking, ttc_weight, ics_terminal, root_cost, goal_tol, max_depth,
                 unsafe, crossing_cos, accel_weight=1.0) -> np.ndarray:
    """The scalar settings of :func:`score_kernel` (``braking`` None: no ICS test and no TTC cost;
    ``P_SEF2``: SEF2's weight on the predicted acceleration, ``accel_weight``, 0 under SEF1)."""
    p = np.zeros(N_PARAMS)
    disc = spec.shape == "disc"
    p[[P_DT, P_GOAL, P_SOCIAL, P_OVERLAP, P_D, P_MIN_GAP]] = (
        spec.dt, weights.goal, weights.social, weights.overlap, weights.d, weights.min_gap)
    if weights.sigma_floor is not None:
        p[[P_FLOOR_ON, P_FLOOR_A, P_FLOOR_B]] = (1.0, *weights.sigma_floor)
    p[P_SEF2] = float(accel_weight) if sef == "sef2" else 0.0  # 0: the factor (1 + 0 |a|) is SEF1's
    if braking is not None:
        p[[P_ICS, P_TTC_W, P_ICS_TERMINAL, P_DECEL, P_MARGIN0, P_MARGIN_RATE, P_V_FAULT, P_BRAKE_STEPS, P_HORIZON]] = (
            1.0, ttc_weight, float(ics_terminal), braking.decel, braking.margin0, braking.margin_rate,
            braking.v_fault, braking.steps(spec.v_max), braking.ttc_horizon)
        p[P_CROSSING_COS] = crossing_cos
    p[[P_ROOT_COST, P_GOAL_TOL, P_MAX_DEPTH, P_UNSAFE]] = (root_cost, goal_tol, max_depth, unsafe)
    hl, hw = spec.length / 2.0, spec.width / 2.0
    p[[P_DISC, P_HL, P_HW, P_R_ROBOT]] = (float(disc), hl, hw, hl if disc else math.hypot(hl, hw))
    return p


@jit
def _social(x, y, rc, rs, mu, sigma, rho, i, vel, prev_vel, par, depth, veh, half, a_c, a_s, a_rad, pre, p):
    """SEF1/SEF2's social term and the number of overlapping agents of node ``i`` (robot at (x, y))."""
    disc = p[P_DISC] > 0.0
    hl, hw, d_social = p[P_HL], p[P_HW], p[P_D]
    social = 0.0
    n_overlap = 0
    for n in range(len(veh)):
        if not near(x, y, mu[i, n, 0], mu[i, n, 1], d_social + p[P_R_ROBOT] + a_rad[n] + 1e-9):
            continue  # gap > d: no social term, no overlap
        g = gap_at(x, y, rc, rs, mu[i, n, 0], mu[i, n, 1], n, veh, half, a_c, a_s, disc, hl, hw, pre)
        if g < 0.0:
            n_overlap += 1
        if g <= d_social:
            u = sigma[i, n, 0] * sigma[i, n, 1] * math.sqrt(1.0 - rho[i, n] ** 2)
            if p[P_FLOOR_ON] > 0.0:
                u = max(u, (p[P_FLOOR_A] + p[P_FLOOR_B] * float(depth)) ** 2)
            term = u / max(g, p[P_MIN_GAP])
            if p[P_SEF2] > 0.0:
                ax = vel[n, 0] - prev_vel[par, n, 0]
                ay = vel[n, 1] - prev_vel[par, n, 1]
                term = term * (1.0 + p[P_SEF2] * (math.sqrt(ax * ax + ay * ay) / p[P_DT]))
            social += term
    return p[P_SOCIAL] * social, n_overlap


@jit
def score_kernel(batch, decision, tree, terms, scratch):
    """Score a batch of new nodes, handed over in five parts (tuples of arrays):

    ``batch`` = (ids, parents, nxt, mu, sigma, rho, revisit); ``decision`` = (goal, scale, ttc_times, veh,
    half, a_h, a_c, a_s, a_rad, speed_lo, speed_hi, p: :func:`score_params`), the constants of the
    decision; ``tree`` = (robot, agent_mu, agent_sigma, agent_rho, agent_vel, reward, terminal, untried,
    depth), the tree's arrays it writes; ``terms`` = (map_cost, map_block, roll, escape), the named terms
    computed in numpy; ``scratch`` = (pre, vel, leaves, back).

    Score the new nodes ``ids`` (children of ``parents``, robot states ``nxt``, predicted Gaussians
    ``mu``/``sigma``/``rho``) and write them into the tree; list the leaves to back up (the new nodes,
    then the ``revisit`` leaves) in ``leaves`` and their rewards in ``back``; returns how many. Scratch
    space: ``pre`` (N, BOX_PAIR), ``vel`` (N, 2); ``leaves`` / ``back`` hold at least K + len(revisit).
    ``map_cost`` (>= K,) / ``map_block`` (>= K,) the drivable map's terms of the new nodes
    (:mod:`planner.road.map_cost`, computed by the caller; zeros / False without a map): the cost adds to the
    node's, a blocked (off-road) node scores like an overlap. ``roll`` (K, N, 2): the agents' velocity in
    the roll-outs (braking test, time to collision) of each new node, from the predictor
    (``rollout_velocity``); empty (0, 0, 2): the implied velocity of the step, as everywhere else.
    ``escape`` (>= K,): nodes spared the braking test (driving through a junction,
    :meth:`planner.road.junction_gap.JunctionGap.escapes`; False without)."""
    ids, parents, nxt, mu, sigma, rho, revisit = batch
    goal, scale, ttc_times, veh, half, a_h, a_c, a_s, a_rad, speed_lo, speed_hi, p = decision
    robot, agent_mu, agent_sigma, agent_rho, agent_vel, reward, terminal, untried, depth = tree
    map_cost, map_block, roll, escape = terms
    pre, vel, leaves, back = scratch
    k = len(ids)
    n_agents = len(veh)
    n_act = len(speed_lo)
    dt = p[P_DT]
    disc = p[P_DISC] > 0.0
    hl, hw, r_robot = p[P_HL], p[P_HW], p[P_R_ROBOT]
    ics = p[P_ICS] > 0.0
    n_rev = len(revisit)
    n_scale = len(scale)
    use_roll = roll.shape[0] > 0
    rvel = np.empty((n_agents, 2))
    for i in range(k):
        node = ids[i]
        par = parents[i]
        x, y, h, v = nxt[i, 0], nxt[i, 1], nxt[i, 2], nxt[i, 3]
        rc = math.cos(h)
        rs = math.sin(h)
        for n in range(n_agents):
            vel[n, 0] = (mu[i, n, 0] - agent_mu[par, n, 0]) / dt
            vel[n, 1] = (mu[i, n, 1] - agent_mu[par, n, 1]) / dt
            if veh[n] and not disc:
                box_pair(h, rc, rs, hl, hw, a_h[n], a_c[n], a_s[n], half[n, 0], half[n, 1], pre, n)
        dx = x - goal[0]
        dy = y - goal[1]
        cost = p[P_GOAL] * (dx * dx + dy * dy)
        d = depth[node]
        social, n_overlap = _social(x, y, rc, rs, mu, sigma, rho, i, vel, agent_vel, par, d, veh, half, a_c, a_s,
                                    a_rad, pre, p)
        cost = cost + social + p[P_OVERLAP] * n_overlap + map_cost[i]  # map: planner/road/map_cost.py
        overlap = n_overlap > 0 or map_block[i]
        unsafe = False
        for n in range(n_agents):
            for c in range(2):
                rvel[n, c] = roll[i, n, c] if use_roll else vel[n, c]
        if overlap:
            rew = 0.0
        else:
            if ics and p[P_TTC_W] > 0.0:
                ttc = time_to_collision_one(x, y, rc, rs, v, mu, i, rvel, veh, half, a_c, a_s, a_rad, disc, hl, hw,
                                            r_robot, pre, ttc_times, p[P_HORIZON], p[P_MARGIN0], p[P_MARGIN_RATE])
                cost = cost + p[P_TTC_W] * (1.0 - ttc / p[P_HORIZON])
            z = (p[P_ROOT_COST] - cost) / scale[min(d, n_scale - 1)]
            rew = 0.5 + 0.5 * min(z, 1.0) if z >= 0.0 else 0.5 * math.exp(min(z, 0.0))
            if ics and not escape[i]:
                fault = fault_gap_one(x, y, rc, rs, v, mu, i, rvel, veh, half, a_c, a_s, a_rad, disc, hl, hw, r_robot,
                                      pre, dt, p[P_DECEL], int(p[P_BRAKE_STEPS]), p[P_MARGIN0], p[P_MARGIN_RATE],
                                      p[P_V_FAULT], p[P_CROSSING_COS])
                if fault < 0.0:
                    unsafe = True
                    rew = rew * (p[P_UNSAFE] * math.exp(2.0 * fault))
        at_goal = math.hypot(x - goal[0], y - goal[1]) <= p[P_GOAL_TOL]
        term = overlap or at_goal or (unsafe and p[P_ICS_TERMINAL] > 0.0)
        for c in range(4):
            robot[node, c] = nxt[i, c]
        for n in range(n_agents):
            for c in range(2):
                agent_mu[node, n, c] = mu[i, n, c]
                agent_sigma[node, n, c] = sigma[i, n, c]
                agent_vel[node, n, c] = vel[n, c]
            agent_rho[node, n] = rho[i, n]
        reward[node] = rew
        terminal[node] = term
        leaves[i] = node
        back[i] = rew
        if term or d >= p[P_MAX_DEPTH]:
            untried[node] = 0
        else:
            n_valid = 0
            for a in range(n_act):
                if v > speed_lo[a] and v < speed_hi[a]:
                    n_valid += 1
            untried[node] = n_valid
    for j in range(n_rev):
        leaves[k + j] = revisit[j]
        back[k + j] = reward[revisit[j]]
    return k + n_rev
