"""Per-root rotations of the agents' heading frames for the fused decoder step (``agent_frame`` models).

An ``agent_frame`` model sees and predicts in each agent's heading frame at the root (``features.
heading_frame``: (cos t, sin t) per agent, world = R(t) local), as training does (``make_batch``). The
fused step therefore keeps each agent's rows in its own frame: the latest mean ``pos``, the root
position ``p0``, the constant-velocity ``base`` and the last displacement are the frame's coordinates
``R^T x`` of the world ones. What crosses between the frames:

* the robot (world, one per node) -> every agent's frame: ONE tiny product ``r (K, 2) @ q (2, 2N)``
  (and the same for the robot's step displacement); the robot columns are then built exactly as for a
  world-frame model (the close-range vector's distance does not depend on the frame);
* the mean, local -> world, into the returned Gaussians: ``x (c, s) + y (-s, c)``;
* the covariance, local -> world: ``[xx, yy, xy]`` is a fixed linear map of ``[sx^2, sy^2, rho sx sy]``
  per agent (:attr:`AgentFrames.cov`), one broadcast multiply and one sum for all K nodes.

Everything here is computed once per root (:class:`AgentFrames`) and shared by all its nodes.
"""

from __future__ import annotations

import torch

RHO_WORLD_MAX = 0.999999  # as features.rotate_gaussian: a rotated correlation is clamped there


class AgentFrames:
    """The heading frames of one root's N agents and the rotations the step needs, precomputed.

    frame (N, 2) float32 ``(cos, sin)``. ``q`` (2, 2N): ``r @ q`` = every agent's ``R^T r`` of world
    vectors ``r`` (K, 2), as (K, N, 2); ``to_local`` (N, 2, 2) the same per (node, agent) vector;
    ``col0`` / ``col1`` (N, 2): the world images of the local x / y axes; ``cov`` (3, 3, 1, N): the
    per-agent map ``[a, b, cxy] -> [xx, yy, xy]`` of a local covariance (``a = sx^2``, ``b = sy^2``,
    ``cxy = rho sx sy``) to the world one."""

    def __init__(self, frame: torch.Tensor):
        frame = frame.detach().float().contiguous()
        n = frame.shape[0]
        c, s = frame[:, 0], frame[:, 1]
        self.frame = frame
        self.to_local = torch.stack([torch.stack([c, s], -1), torch.stack([-s, c], -1)], -2)  # R^T, (N, 2, 2)
        self.q = self.to_local.permute(2, 0, 1).reshape(2, 2 * n).contiguous()  # q[j, 2a + i] = R_a^T[i, j]
        self.col0 = frame
        self.col1 = torch.stack([-s, c], dim=-1).contiguous()
        cc, ss, cs = c * c, s * s, c * s
        cov = torch.stack([
            torch.stack([cc, ss, -2.0 * cs]),  # xx = c^2 a + s^2 b - 2cs cxy
            torch.stack([ss, cc, 2.0 * cs]),  # yy = s^2 a + c^2 b + 2cs cxy
            torch.stack([cs, -cs, cc - ss]),  # xy = cs (a - b) + (c^2 - s^2) cxy
        ])  # (3, 3, N)
        self.cov = cov.view(3, 3, 1, n).contiguous()
        self.cov_cols = [self.cov[:, j].contiguous() for j in range(3)]  # (3, 1, N): the weights of a, b, cxy

    @property
    def n(self) -> int:
        return self.frame.shape[0]

    def to_frames(self, x: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
        """World vectors x (K, 1, 2) (one per node) or (K, N, 2) (one per node and agent), float32 ->
        every agent's frame, (K, N, 2), computed in ``out`` (>= 2 K N contiguous floats)."""
        k, n = x.shape[0], self.n
        res = out[: 2 * k * n]
        if x.shape[1] == 1:
            torch.mm(x.view(k, 2), self.q, out=res.view(k, 2 * n))
        else:
            torch.sum(x.unsqueeze(-2) * self.to_local, dim=-1, out=res.view(k, n, 2))
        return res.view(k, n, 2)

    def to_world(self, local: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
        """Positions or vectors (K, N, 2) in the agents' frames -> world, into ``out`` (K, N, 2)."""
        torch.mul(local[..., :1], self.col0, out=out)
        return out.addcmul_(local[..., 1:], self.col1)

    def gaussian_to_world(self, g: torch.Tensor, sigma: torch.Tensor, rho: torch.Tensor, world: torch.Tensor) -> None:
        """Local Gaussians in the head rows ``g`` (5, K*N): sx, sy, rho in rows 2..4 (overwritten) ->
        world sigma (K, N, 2) and rho (K, N), written into those (float64) outputs; scratch ``world``
        (3, K, N). Rows 2..4 become ``[a, b, cxy]`` in place and ``world = cov [a, b, cxy]`` is three
        broadcast multiply-adds (few buffers: this runs after the LSTM products, when they are cold).

        The world variances need no clamp: with |rho| <= RHO_MAX < 1 the covariance is positive definite
        and its diagonal stays >= (1 - RHO_MAX) min(sx^2, sy^2) > 0 in float32."""
        k, n = sigma.shape[:2]
        g[4].mul_(g[2]).mul_(g[3])
        g[2:4].square_()
        abc = g[2:5].view(3, k, n)
        torch.mul(self.cov_cols[0], abc[0], out=world)
        world.addcmul_(self.cov_cols[1], abc[1])
        world.addcmul_(self.cov_cols[2], abc[2])
        torch.sqrt(world[:2], out=sigma.permute(2, 0, 1))
        torch.div(world[2], sigma[..., 0], out=rho)
        rho.div_(sigma[..., 1]).clamp_(-RHO_WORLD_MAX, RHO_WORLD_MAX)
