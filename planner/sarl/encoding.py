"""The value network's input: the joint state in the robot-centric frame (CrowdNav's ``rotate``).

The frame has its origin at the robot and its x-axis pointing at the robot's goal. Per human, 13 numbers:

====  ==========================================================================================
0-5   robot: ``dg`` (distance to goal), ``v_pref``, ``theta`` (heading minus the frame angle for a
      unicycle robot, 0 for a holonomic one), ``radius``, ``vx``, ``vy`` (velocity in the frame)
6-12  human: ``px``, ``py`` (position relative to the robot, in the frame), ``vx``, ``vy``, ``radius``,
      ``da`` (robot-human centre distance), ``radius_sum``
====  ==========================================================================================

Everything is vectorised over a leading batch of B joint states (B = the actions of one decision, or a
training batch); every joint state has the same N humans.
"""

from __future__ import annotations

import numpy as np

SELF_DIM = 6
HUMAN_DIM = 7
JOINT_DIM = SELF_DIM + HUMAN_DIM


def joint_state(robot_pos, robot_vel, goal, robot_radius: float, v_pref: float, human_pos, human_vel,
                human_radius, robot_theta=None) -> np.ndarray:
    """(B, N, 13) float32.

    robot_pos, robot_vel: (B, 2) world frame; goal: (2,); robot_theta: (B,) world heading (unicycle
    robots) or None (holonomic: theta = 0); human_pos, human_vel: (B, N, 2) or (N, 2) (the same humans for
    every row); human_radius: scalar or (N,).
    """
    rp = np.asarray(robot_pos, dtype=float).reshape(-1, 2)
    rv = np.asarray(robot_vel, dtype=float).reshape(-1, 2)
    b = rp.shape[0]
    hp = np.asarray(human_pos, dtype=float)
    hv = np.asarray(human_vel, dtype=float)
    if hp.ndim == 2:
        hp = np.broadcast_to(hp, (b,) + hp.shape)
        hv = np.broadcast_to(hv, (b,) + hv.shape)
    n = hp.shape[1]
    d = np.asarray(goal, dtype=float)[None, :] - rp  # (B, 2)
    rot = np.arctan2(d[:, 1], d[:, 0])
    c, s = np.cos(rot)[:, None], np.sin(rot)[:, None]  # (B, 1)
    out = np.empty((b, n, JOINT_DIM), dtype=np.float64)
    out[:, :, 0] = np.hypot(d[:, 0], d[:, 1])[:, None]
    out[:, :, 1] = float(v_pref)
    out[:, :, 2] = 0.0 if robot_theta is None else (np.asarray(robot_theta, dtype=float).reshape(b) - rot)[:, None]
    out[:, :, 3] = float(robot_radius)
    out[:, :, 4] = rv[:, 0:1] * c + rv[:, 1:2] * s
    out[:, :, 5] = rv[:, 1:2] * c - rv[:, 0:1] * s
    rel = hp - rp[:, None, :]
    out[:, :, 6] = rel[..., 0] * c + rel[..., 1] * s
    out[:, :, 7] = rel[..., 1] * c - rel[..., 0] * s
    out[:, :, 8] = hv[..., 0] * c + hv[..., 1] * s
    out[:, :, 9] = hv[..., 1] * c - hv[..., 0] * s
    hr = np.broadcast_to(np.asarray(human_radius, dtype=float), (n,))
    out[:, :, 10] = hr[None, :]
    out[:, :, 11] = np.hypot(rel[..., 0], rel[..., 1])
    out[:, :, 12] = float(robot_radius) + hr[None, :]
    return out.astype(np.float32)
