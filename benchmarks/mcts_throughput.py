"""MCTS throughput with the response RNN: nodes expanded per second and per decision, for K x N.

    PYTHONPATH=. python benchmarks/mcts_throughput.py [--budget-ms 300] [--threads 1] [--decisions 4]
        [--ks 1,10,40,160] [--ns 2,6,12] [--engines numba,numpy] [--decoders numba,torch]

The planner runs with its defaults (ics, prior, time-to-collision cost on) and the SUMO robot's action
set ``ActionSet.for_robot(1.0, 2.0, 0.2)``. Each (tree engine ``SearchConfig.engine``, decoder engine
``RNNPredictor.engine``) pair gets a planner of its own (rows: ``engine``, ``decoder``); their decisions
alternate (A B B A ...) within the cell, so their figures share the load.

Per cell (K nodes per iteration, N agents) and engine:

* ``predictor_nodes_per_s``: the raw batched predictor alone, K * (pool.read + step + pool.write) per
  second on random node ids of a small pool (1 + 8K nodes: cache-warm; the least any tree search must
  do per batch);
* extra fields ``predictor_nodes_per_s_full_pool`` / ``ratio_full_pool``: the same on random ids of a pool
  as large as the planner's (its tree capacity), so the cost of reading and writing a large pool is
  counted as predictor cost; ``tree_ms_per_iter``: decision time minus set-up and predictor time, per
  iteration (what the tree itself costs: selection, expansion, scoring, backup and the loop), beside
  ``predictor_ms_per_iter`` (the predictor's read + step + write inside the decisions) and their ratio
  ``tree_share``;
* ``nodes_per_s`` / ``nodes_per_decision``: the planner under a wall-clock budget (receding horizon:
  every decision encodes, allocates its pool, searches); ``ratio`` = nodes_per_s / predictor_nodes_per_s
  (how much the tree costs); ``p50_ms`` / ``p95_ms``: decision latency measured around ``plan()``;
  ``setup_ms``: of which encoding + the predictor's pool allocation.

The raw rates and the planners are measured back to back in the same cell, so the ratios are within one
run; ``tree_speedup`` (in ``RESULT``'s ``engines``) is each cell's numpy tree time over the numba one.
Uses H3's shipped checkpoint (``load_default(1)``; ``--data``: another shipped model), or a freshly initialised RNN of the same architecture
if there is none (said in the output). Final line: ``RESULT {json}``, with the 1-minute load average.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np
import torch
from tqdm import tqdm

from planner.mcts.planner import MCTSPlanner, PlannerConfig
from planner.types import PEDESTRIAN, ActionSet, Observation, PlannerContext, RobotSpec

H = 20


WORLD_MODELS = {"orca": "orca_mixed_dt1"}
"""``--data`` names of models shipped with a world (``sumo_crowd/models``): ``orca`` is the ORCA world's default."""


def load_predictor(decoder: str = "numba", data: str | None = None):
    """The shipped planner model (``load_default(1)``; ``data``: ``load_default(1, data)``, or ``orca``: the
    ORCA world's default, ``sumo_crowd/models/orca_mixed_dt1``) with the decoder step's pointwise work run
    by ``decoder`` (``RNNPredictor.engine``: ``numba`` compiled passes, ``torch`` the issue-9 passes)."""
    try:
        from planner.predictors.defaults import load_default
        from planner.predictors.rnn_predictor import RNNPredictor

        if data in WORLD_MODELS:
            from planner.predictors.checkpoint import load
            from sumo_crowd.models import MODELS_DIR

            model, meta = load(MODELS_DIR / WORLD_MODELS[data])
            return RNNPredictor(model, meta=meta, engine=decoder), f"shipped checkpoint sumo_crowd/models/{WORLD_MODELS[data]}"
        pred = load_default(1) if data is None else load_default(1, data)
        if decoder != pred.engine:
            pred = RNNPredictor(pred.model, pred.name, pred.meta, pred.precision, decoder)
        return pred, "shipped checkpoint response_rnn_dt1" + ("" if data is None else f" ({data})")
    except Exception as e:  # noqa: BLE001 - any failure: fall back, and say so
        from planner.predictors.response_rnn import ModelConfig, ResponseRNN
        from planner.predictors.rnn_predictor import RNNPredictor

        torch.manual_seed(0)
        return RNNPredictor(ResponseRNN(ModelConfig(lookahead=1)), engine=decoder), f"FRESHLY INITIALISED RNN (no checkpoint: {e})"


def crowd_obs(n: int, rng: np.random.Generator, spec: RobotSpec) -> Observation:
    """N pedestrians walking across the robot's way to a goal 20 m ahead."""
    pos = np.stack([rng.uniform(2.0, 12.0, n), rng.uniform(-4.0, 4.0, n)], axis=1)
    vel = np.stack([rng.uniform(-0.3, 0.3, n), rng.choice([-1.0, 1.0], n) * rng.uniform(0.8, 1.4, n)], axis=1)
    steps = np.arange(H - 1, -1, -1)[None, :, None] * spec.dt
    robot = np.array([0.0, 0.0, 0.0, 1.0])
    return Observation(
        t=0.0,
        robot=robot,
        goal=np.array([20.0, 0.0]),
        robot_history=robot[None, :2] - np.array([[1.0, 0.0]]) * steps[0],
        agent_ids=tuple(f"p{i}" for i in range(n)),
        agent_kind=np.full(n, PEDESTRIAN, dtype=np.int8),
        agent_pos=pos,
        agent_vel=vel,
        agent_heading=np.arctan2(vel[:, 1], vel[:, 0]),
        agent_size=np.full((n, 2), 0.6),
        agent_history=pos[:, None, :] - vel[:, None, :] * steps,
        robot_spec=spec,
    )


def raw_predictor_rate(pred, obs: Observation, k: int, seconds: float, rng: np.random.Generator, cap: int | None = None) -> float:
    """K-node batches per second: read K random nodes, step, write K random nodes of a ``cap``-node pool
    (default 1 + 8K)."""
    cap = max(cap or 1 + k * 8, 1 + k * 8)
    pool = pred.make_pool(cap, pred.root(obs))
    now = np.zeros((k, 2))
    nxt = now + np.array([0.2, 0.0])
    states, _ = pred.step(pool.read(np.zeros(k, dtype=np.int64)), now, nxt)
    pool.write(np.arange(1, k + 1), states)
    ids = rng.integers(0, k + 1 if cap == 1 + k * 8 else cap, size=(64, k))
    out = rng.integers(1, cap, size=(64, k))
    calls, t0 = 0, time.perf_counter()
    while True:
        j = calls % 64
        states, _ = pred.step(pool.read(ids[j]), now, nxt)
        pool.write(out[j], states)
        calls += 1
        el = time.perf_counter() - t0
        if el >= seconds and calls >= 5:
            return k * calls / el


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-ms", type=float, default=300.0)
    ap.add_argument("--threads", type=int, default=1, help="torch threads (the mcts-rnn planners' default is 1)")
    ap.add_argument("--decisions", type=int, default=4, help="measured decisions per cell (after 2 warm-ups)")
    ap.add_argument("--ks", default="1,10,40,160")
    ap.add_argument("--ns", default="2,6,12")
    ap.add_argument("--raw-seconds", type=float, default=0.6)
    ap.add_argument("--engines", default="numba,numpy", help="tree engines to compare (SearchConfig.engine)")
    ap.add_argument("--decoders", default="numba", help="decoder step engines (RNNPredictor.engine): numba, torch")
    ap.add_argument("--data", default=None, help="the shipped model: default the planner's (load_default(1)); "
                    "a data set (mixed, vci_sumo, ...: load_default(1, data)) or orca (the ORCA world's default)")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    ks = [int(x) for x in args.ks.split(",")]
    ns = [int(x) for x in args.ns.split(",")]
    decoders = args.decoders.split(",")
    arms = [(e, d) for d in decoders for e in args.engines.split(",")]  # (tree engine, decoder engine)
    engines = args.engines.split(",")
    preds = {d: load_predictor(d, args.data) for d in decoders}
    source = preds[decoders[0]][1]
    print(f"predictor: {source}; torch threads {torch.get_num_threads()}; budget {args.budget_ms} ms", file=sys.stderr)
    spec = RobotSpec()
    action_set = ActionSet.for_robot(1.0, 2.0, 0.2)
    rng = np.random.default_rng(0)
    rows = []
    load = [os.getloadavg()[0]]
    cells = [(k, n) for k in ks for n in ns]
    for k, n in tqdm(cells, desc="cells", file=sys.stderr):
        obs = crowd_obs(n, rng, spec)
        raw_before = {d: raw_predictor_rate(p, obs, k, args.raw_seconds / 2, rng) for d, (p, _) in preds.items()}
        planners, stats = {}, {}
        for arm in arms:
            engine, dec = arm
            planners[arm] = MCTSPlanner(preds[dec][0], PlannerConfig(k=k, budget_ms=args.budget_ms, engine=engine))
            planners[arm].reset(PlannerContext(goal=obs.goal, robot_spec=spec, action_set=action_set), seed=0)
            stats[arm] = {key: [] for key in ("lat", "nodes", "setup", "pred", "iters")}
        for d in range(2 + args.decisions):
            for arm in arms if d % 2 == 0 else arms[::-1]:
                planner = planners[arm]
                t = time.perf_counter()
                planner.plan(obs)
                el = time.perf_counter() - t
                if d >= 2:  # warm-ups let the adaptive tree capacity settle (and compile the kernels)
                    info, st = planner.last_info, stats[arm]
                    st["lat"].append(el * 1000.0)
                    st["nodes"].append(info["nodes_expanded"])
                    st["setup"].append(info["setup_ms"])
                    st["pred"].append(info["predictor_ms"])
                    st["iters"].append(info["iterations"])
        # the raw rates bracket the planners' decisions (half before, half after) to even out load drift
        raw = {d: 0.5 * (raw_before[d] + raw_predictor_rate(p, obs, k, args.raw_seconds / 2, rng)) for d, (p, _) in preds.items()}
        load.append(os.getloadavg()[0])
        for arm in arms:
            engine, dec = arm
            st = stats[arm]
            lat = st["lat"]
            nps = float(np.sum(st["nodes"]) / (np.sum(lat) / 1000.0))
            raw_full = raw_predictor_rate(preds[dec][0], obs, k, args.raw_seconds / 2, rng, cap=planners[arm]._search.tree.capacity)
            iters = max(np.sum(st["iters"]), 1)
            tree_ms = float((np.sum(lat) - np.sum(st["setup"]) - np.sum(st["pred"])) / iters)
            pred_ms = float(np.sum(st["pred"]) / iters)
            row = {
                "K": k,
                "N": n,
                "engine": engine,
                "decoder": dec,
                "nodes_per_s": round(nps, 1),
                "nodes_per_decision": round(float(np.mean(st["nodes"])), 1),
                "predictor_nodes_per_s": round(raw[dec], 1),
                "ratio": round(nps / raw[dec], 3),
                "p50_ms": round(float(np.percentile(lat, 50)), 1),
                "p95_ms": round(float(np.percentile(lat, 95)), 1),
                "budget_ms": args.budget_ms,
                "setup_ms": round(float(np.mean(st["setup"])), 1),
                "predictor_nodes_per_s_full_pool": round(raw_full, 1),
                "ratio_full_pool": round(nps / raw_full, 3),
                "tree_ms_per_iter": round(tree_ms, 3),
                "predictor_ms_per_iter": round(pred_ms, 3),
                "tree_share": round(tree_ms / max(pred_ms, 1e-9), 3),
            }
            rows.append(row)
            tqdm.write(
                f"K={k:4d} N={n:3d} {engine:6s} {dec:6s} nodes/s {row['nodes_per_s']:9.0f} nodes/decision {row['nodes_per_decision']:8.0f} "
                f"raw {row['predictor_nodes_per_s']:9.0f} ratio {row['ratio']:.2f} (full pool {row['ratio_full_pool']:.2f}) "
                f"tree {row['tree_ms_per_iter']:.3f} ms/it vs predictor {row['predictor_ms_per_iter']:.3f} ms/it "
                f"p50 {row['p50_ms']:.0f} p95 {row['p95_ms']:.0f} ms (setup {row['setup_ms']:.0f} ms)",
                file=sys.stderr,
            )
    speedups = {}
    if "numba" in engines and "numpy" in engines:
        by = {(r["K"], r["N"], r["engine"]): r for r in rows if r["decoder"] == decoders[0]}
        speedups = {f"K{k}_N{n}": round(by[k, n, "numpy"]["tree_ms_per_iter"] / max(by[k, n, "numba"]["tree_ms_per_iter"], 1e-9), 2)
                    for k, n in cells}
    print("RESULT " + json.dumps({"predictor": source, "threads": torch.get_num_threads(), "load_1min": [round(x, 2) for x in load],
                                  "engines": {"tree_speedup": speedups}, "rows": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
