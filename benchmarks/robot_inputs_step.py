"""What the issue-10 model options cost the planner's batched decoder step: the same fused step for K
nodes x N agents with the issue-3 input layout (relative robot position; ``base``), with the agent
heading frame (``frame``: robot rotated into each agent's frame, means and covariances rotated back),
with ``robot_vel`` + ``robot_prox`` (``vp``) and with both (``frame_vp``, the shipped ``vci`` and
``vci_sumo`` layout), interleaved in one run, per precision. (The ``social`` option is encoder-only and
adds nothing to the step.)

    PYTHONPATH=. python benchmarks/robot_inputs_step.py [--repeats 300] [--threads 1] [--precisions float32,bfloat16]

Each timed call is one ``RNNPredictor.step`` on states freshly read from a pool (as the tree steps
them), the variants in a new random order each repeat. Prints a table and a final line ``RESULT {"rows": [{"K", "N", "precision", "<variant>_ms",
"<variant>_cpu_ms", "<variant>_ratio", ...}, ...]}``: medians over interleaved repeats of the wall time
and of the thread's CPU time (``time.thread_time``: what a loaded machine's preemptions do not inflate);
ratios (of CPU times) against ``base`` within one run. Random weights: the step's cost does not depend on
their values.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np
import torch

from planner.predictors.precision import bf16_native
from planner.predictors.response_rnn import ModelConfig, ResponseRNN
from planner.predictors.rnn_predictor import RNNPredictor

VARIANTS = {"base": {}, "frame": {"agent_frame": True}, "vp": {"robot_vel": True, "robot_prox": True},
            "frame_vp": {"robot_vel": True, "robot_prox": True, "agent_frame": True}}


def _predictor(options: dict, precision: str) -> RNNPredictor:
    torch.manual_seed(0)
    cfg = ModelConfig(lookahead=1, use_kind=True, residual_cv=True, **options)
    return RNNPredictor(ResponseRNN(cfg), precision=precision)


def _pool(pred, k, n, rng):
    hist = np.cumsum(rng.normal(0.2, 0.05, (n, 20, 2)), axis=1)
    rob = np.cumsum(np.full((20, 2), 0.3), axis=0)
    pool = pred.make_pool(k + 1, pred.encode(hist, rob, np.zeros(n)))
    first = pred.step(pool.read(np.zeros(k, dtype=np.int64)), rob[-1:].repeat(k, 0), rob[-1:].repeat(k, 0) + 0.3)[0]
    pool.write(np.arange(1, k + 1), first)
    return pool, rob


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=300)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--precisions", default=None, help="comma-separated; default float32 (+ bfloat16 where native)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    precisions = args.precisions.split(",") if args.precisions else ["float32"] + (["bfloat16"] if bf16_native() else [])
    rng = np.random.default_rng(0)
    load0 = os.getloadavg()[0]
    rows = []
    for precision in precisions:
        preds = {name: _predictor(opt, precision) for name, opt in VARIANTS.items()}
        names = list(preds)
        for k in (10, 40, 160):
            for n in (6, 12):
                pools = {name: _pool(p, k, n, np.random.default_rng(k * 100 + n)) for name, p in preds.items()}
                now = pools["base"][1][-1] + rng.normal(0, 0.3, (k, 2))
                nxt = now + rng.normal(0, 0.3, (k, 2))
                ids = np.arange(1, k + 1)
                wall = {name: [] for name in preds}
                cpu = {name: [] for name in preds}
                shuffle = np.random.default_rng(k * 1000 + n)
                for rep in range(10 + args.repeats):
                    for name in [names[i] for i in shuffle.permutation(len(names))]:  # no fixed neighbours
                        p = preds[name]
                        states = pools[name][0].read(ids)
                        t0, c0 = time.perf_counter(), time.thread_time()
                        p.step(states, now, nxt)
                        c1, t1 = time.thread_time(), time.perf_counter()
                        if rep >= 10:
                            wall[name].append(t1 - t0)
                            cpu[name].append(c1 - c0)
                ms = {x: statistics.median(wall[x]) * 1e3 for x in preds}
                cms = {x: statistics.median(cpu[x]) * 1e3 for x in preds}
                row = {"K": k, "N": n, "precision": precision, **{f"{x}_ms": round(v, 4) for x, v in ms.items()},
                       **{f"{x}_cpu_ms": round(v, 4) for x, v in cms.items()}}
                row.update({f"{x}_ratio": round(cms[x] / cms["base"], 3) for x in preds if x != "base"})
                rows.append(row)
                print(f"{precision:8s} K={k:4d} N={n:3d}  cpu " + "  ".join(f"{x} {v:7.4f} ms" for x, v in cms.items())
                      + "  ratios " + " ".join(f"{row[f'{x}_ratio']:.3f}" for x in preds if x != "base"), flush=True)
    load1 = os.getloadavg()[0]
    print("RESULT " + json.dumps({"threads": torch.get_num_threads(), "load_avg_1min": [round(load0, 2), round(load1, 2)],
                                  "rows": rows}))


if __name__ == "__main__":
    main()
