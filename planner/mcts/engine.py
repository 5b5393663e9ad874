"""The compiled engine of :class:`planner.mcts.search.MCTS` (``SearchConfig.engine = "numba"``).

One iteration is four kernel calls around the predictor's: :func:`select_kernel`, :func:`expand_kernel`
(action choice, kinematics, the children's structure), the batched ``predictor.step``,
:func:`score_kernel` (SEFs, roll-outs, rewards, node writes) and :func:`backup_kernel`. The kernels work
in scratch buffers allocated once per search (they do not check bounds: :meth:`CompiledEngine._buffers`
sizes them). The random numbers are drawn here, exactly as the numpy engine draws them (one
``rng.random((K, A))`` per iteration), so the two engines grow the same tree
(``tests/planner/test_mcts_engines.py``).
"""

from __future__ import annotations

import math
import time

import numpy as np

from planner.safety.braking import CROSSING_COS
from planner.kinematics import unicycle_step
from planner.mcts.kernels import backup_kernel, expand_kernel, log_table, select_kernel, work_buffers
from planner.mcts.kernels_score import BOX_PAIR, score_kernel, score_params
from planner.mcts.scoring import UNSAFE_SCALE, escapes, extra_cost

_C = np.ascontiguousarray


class CompiledEngine:
    """Per-search constants of the kernels; :meth:`start` per decision, :meth:`iterate` per iteration."""

    def __init__(self, mcts):
        self.mcts = mcts
        aset = mcts.action_set
        na, ny = len(aset.accels), len(aset.yaws)
        self._accels = np.asarray(aset.accels, dtype=np.float64)
        self._yaws = np.asarray(aset.yaws, dtype=np.float64)
        ia, iy = np.meshgrid(np.arange(na), np.arange(ny), indexing="ij")
        self._a_idx, self._y_idx = _C(ia.ravel(), dtype=np.int64), _C(iy.ravel(), dtype=np.int64)
        self._acc, self._yaw = _C(mcts._acc, dtype=np.float64), _C(mcts._yaw, dtype=np.float64)
        self._lo, self._hi = _C(mcts._speed_lo.ravel()), _C(mcts._speed_hi.ravel())
        self._log = log_table(1024)
        self._k = 0
        self._buffers(mcts.config.k)

    def _buffers(self, k: int) -> None:
        """Scratch space for batches of up to ``k`` nodes (the kernels do not check bounds)."""
        if k > self._k:
            self._k = k
            self._ibuf, self._fbuf = work_buffers(k, len(self.mcts.action_set))
            self._states = np.zeros((2, k, 4))
            self._leaves, self._back = np.zeros(2 * k, np.int64), np.zeros(2 * k)
            self._no_map_cost, self._no_map_block = np.zeros(k), np.zeros(k, dtype=np.bool_)
            self._no_roll = np.zeros((0, 0, 2))

    def start(self, run) -> None:
        """Constants of this decision (after :meth:`MCTS.start` built ``run``)."""
        cfg, spec = self.mcts.config, self.mcts.spec
        discs = run.discs
        n = len(discs.radii)
        if discs.centred:
            veh, half, heading = np.zeros(n, dtype=bool), np.zeros((n, 2)), np.zeros(n)
        else:
            veh, half, heading = discs.veh, discs.half, discs.heading
        self._veh, self._a_h = _C(veh, dtype=np.bool_), _C(heading, dtype=np.float64)
        self._half = np.array(half, dtype=np.float64)  # a copy: pedestrians' rows get their radius below
        self._a_c, self._a_s = np.cos(self._a_h), np.sin(self._a_h)
        self._pre, self._vel = np.zeros((n, BOX_PAIR)), np.zeros((n, 2))
        radius = _C(discs.radii[:, 0], dtype=np.float64)  # pedestrians' discs; the kernels read them from half
        self._half[~self._veh] = radius[~self._veh, None]
        self._a_rad = np.where(self._veh, np.hypot(self._half[:, 0], self._half[:, 1]), radius)
        braking = run.braking
        self._params = score_params(spec, run.weights, cfg.sef, braking, cfg.ttc_weight, cfg.ics_terminal,
                                    run.scale.root_goal_cost, run.goal_tolerance, cfg.max_depth, UNSAFE_SCALE,
                                    CROSSING_COS, cfg.sef2_accel_weight)
        self._scale = _C(run.scale.scale, dtype=np.float64)
        self._goal = _C(run.goal[:2], dtype=np.float64)
        horizon, samples = (braking.ttc_horizon, braking.ttc_samples) if braking is not None else (1.0, 1)
        self._ttc_times = np.linspace(0.0, horizon, samples + 1)[1:]
        prior = run.prior
        self._prior = (np.array([spec.v_max, prior.decel, prior.goal_tolerance]) if prior is not None
                       else np.zeros(3))
        self._widen = (True, float(cfg.widen[0]), float(cfg.widen[1])) if cfg.widen is not None else (False, 0.0, 0.0)

    def _select(self, tree, k: int, c: float, normalise: bool, virtual_loss: bool) -> tuple[int, int]:
        self._buffers(k)
        if tree.visits[0] >= len(self._log):  # the root has the most visits
            self._log = log_table(2 ** int(math.ceil(math.log2(tree.visits[0] + 2))))
        return select_kernel(tree.kids, tree.visits, tree.value_sum, tree.n_children, tree.avail, self._log, int(k),
                             float(c), bool(normalise), bool(virtual_loss), self._ibuf, self._fbuf)

    def select(self, tree, k: int, c: float, normalise: bool, virtual_loss: bool):
        """:func:`planner.mcts.select.select_batch` (copies of the kernel's output)."""
        n_exp, n_rev = self._select(tree, k, c, normalise, virtual_loss)
        b = self._ibuf
        return b[0, :n_exp].copy(), b[1, :n_exp].copy(), b[2, :n_rev].copy()

    def iterate(self, run, k: int) -> int:
        """One iteration of :meth:`MCTS.iterate` (K = ``k``); returns the nodes expanded (0: every
        descent ended in a terminal or depth-limited leaf, backed up again). Adds the predictor's time
        to ``run.predictor_s``."""
        cfg, spec = self.mcts.config, self.mcts.spec
        tree = run.tree
        n_exp, n_rev = self._select(tree, k, cfg.c, cfg.normalise, cfg.virtual_loss)
        b = self._ibuf
        revisit = b[2, :n_rev]
        if n_exp == 0:
            backup_kernel(revisit, tree.reward[revisit], tree.ancestors, tree.visits, tree.value_sum, tree.untried,
                          tree.n_children, tree.avail, *self._widen)
            return 0
        rnd = run.rng.random((n_exp, tree.n_actions))  # the numpy engine's draw
        total = expand_kernel(
            n_exp, rnd, tree.size, self._goal, run.prior is not None, self._prior, self._accels, self._yaws,
            self._a_idx, self._y_idx, self._acc, self._yaw, self._lo, self._hi, tree.robot, tree.untried,
            tree.parent, tree.action, tree.depth, tree.children, tree.kids, tree.n_children, tree.ancestors,
            tree.visits, tree.value_sum, tree.terminal, float(spec.dt), float(spec.v_max), b, self._fbuf,
            self._states)
        parents, ids = b[3, :total], b[5, :total]
        now, nxt = self._states[0, :total], self._states[1, :total]
        tree.size += total
        self._predict_score(run, parents, ids, now, nxt, revisit)
        return total

    def grow(self, run, parents, actions) -> None:
        """:meth:`MCTS._grow` without revisits: children (parents, actions) added, predicted, scored and
        backed up (the tree's reuse replays inherited nodes through here)."""
        mcts, tree, spec = self.mcts, run.tree, self.mcts.spec
        self._buffers(len(parents))
        now = tree.robot[parents]
        nxt = _C(unicycle_step(now, mcts._acc[actions], mcts._yaw[actions], spec.dt, spec.v_max))
        ids = tree.add_children(parents, actions)
        self._predict_score(run, _C(parents, dtype=np.int64), ids, now, nxt, np.zeros(0, np.int64))

    def _predict_score(self, run, parents, ids, now, nxt, revisit) -> None:
        """The batched predictor step of the new nodes ``ids``, then their scores and the backup."""
        tree, pool = run.tree, run.pool
        tp = time.perf_counter()
        states, g = self.mcts.predictor.step(pool.read(tree.pool_id[parents]), now[:, :2], nxt[:, :2])
        pool.write(tree.pool_id[ids], states)
        run.predictor_s += time.perf_counter() - tp
        f64 = np.float64
        map_cost, map_block = self._no_map_cost, self._no_map_block
        if run.road is not None:  # --- drivable map (planner/road/map_cost.py), in numpy for the K new nodes ---
            terms = run.road.terms(nxt)
            map_cost, map_block = _C(terms.cost, dtype=f64), _C(terms.offroad, dtype=np.bool_)
        depth = tree.depth[ids]
        extra = extra_cost(run, nxt, depth)  # gap acceptance, route, stop line: added to the map's cost
        if extra is not None:
            map_cost = _C(map_cost[:len(ids)] + extra, dtype=f64)
        roll = run.rollout(depth) if run.rollout is not None else None
        roll = self._no_roll if roll is None else _C(roll, dtype=f64)
        escape = escapes(run, nxt, depth)
        escape = self._no_map_block if escape is None else _C(escape, dtype=np.bool_)
        m = score_kernel(
            (ids, parents, nxt, _C(g.mu, dtype=f64), _C(g.sigma, dtype=f64), _C(g.rho, dtype=f64), revisit),
            (self._goal, self._scale, self._ttc_times, self._veh, self._half, self._a_h, self._a_c, self._a_s,
             self._a_rad, self._lo, self._hi, self._params),
            (tree.robot, tree.agent_mu, tree.agent_sigma, tree.agent_rho, tree.agent_vel, tree.reward, tree.terminal,
             tree.untried, tree.depth),
            (map_cost, map_block, roll, escape),
            (self._pre, self._vel, self._leaves, self._back))
        backup_kernel(self._leaves[:m], self._back[:m], tree.ancestors, tree.visits, tree.value_sum, tree.untried,
                      tree.n_children, tree.avail, *self._widen)
