"""What the richer robot inputs (robot step displacement + close-range vector, issue 10) cost the
planner's batched decoder step: the same step for K nodes x N agents with the shipped input layout
(relative robot position) and with ``robot_vel`` + ``robot_prox``, interleaved in one run.

    python benchmarks/robot_inputs_step.py [--repeats 300] [--threads 1]

Prints a table and a final line ``RESULT {"rows": [{"K", "N", "base_ms", "rich_ms", "ratio"}, ...]}``
(medians over interleaved repeats; ratio = rich / base, within one run). Random weights: the step's
cost does not depend on their values.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
import torch

from planner.predictors.response_rnn import ModelConfig, ResponseRNN
from planner.predictors.rnn_predictor import RNNPredictor


def _predictor(rich: bool) -> RNNPredictor:
    torch.manual_seed(0)
    cfg = ModelConfig(lookahead=1, use_kind=True, residual_cv=True, robot_vel=rich, robot_prox=rich)
    return RNNPredictor(ResponseRNN(cfg))


def _states(pred, k, n, rng):
    hist = np.cumsum(rng.normal(0.2, 0.05, (n, 20, 2)), axis=1)
    rob = np.cumsum(np.full((20, 2), 0.3), axis=0)
    root = pred.encode(hist, rob, np.zeros(n))
    pool = pred.make_pool(k + 1, root)
    first = pred.step(pool.read(np.zeros(k, dtype=np.int64)), rob[-1:].repeat(k, 0), rob[-1:].repeat(k, 0) + 0.3)[0]
    pool.write(np.arange(1, k + 1), first)
    return pool.read(np.arange(1, k + 1)), rob


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=300)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    preds = {"base": _predictor(False), "rich": _predictor(True)}
    rng = np.random.default_rng(0)
    rows = []
    for k in (10, 40, 160):
        for n in (6, 12):
            st = {name: _states(p, k, n, np.random.default_rng(k * 100 + n)) for name, p in preds.items()}
            now = st["base"][1][-1] + rng.normal(0, 0.3, (k, 2))
            nxt = now + rng.normal(0, 0.3, (k, 2))
            times = {name: [] for name in preds}
            for _ in range(10):
                for name, p in preds.items():
                    p.step(st[name][0], now, nxt)
            for _ in range(args.repeats):
                for name, p in preds.items():
                    t0 = time.perf_counter()
                    p.step(st[name][0], now, nxt)
                    times[name].append(time.perf_counter() - t0)
            b, r = (statistics.median(times[x]) * 1e3 for x in ("base", "rich"))
            rows.append({"K": k, "N": n, "base_ms": round(b, 4), "rich_ms": round(r, 4), "ratio": round(r / b, 3)})
            print(f"K={k:4d} N={n:3d}  base {b:8.4f} ms  vel+prox {r:8.4f} ms  ratio {r / b:5.2f}")
    print("RESULT " + json.dumps({"rows": rows}))


if __name__ == "__main__":
    main()
