"""What the issue-10 model options cost the planner's batched decoder step: the same step for K nodes
x N agents with the shipped input layout (relative robot position; ``base``), with ``robot_vel`` +
``robot_prox`` (``vp``) and with those in the agent heading frame (``frame_vp``: inputs rotated into each
agent's frame, means and covariances rotated back), interleaved in one run. (The ``social`` option is
encoder-only and adds nothing to the step.)

    PYTHONPATH=. python benchmarks/robot_inputs_step.py [--repeats 300] [--threads 1]

Prints a table and a final line ``RESULT {"rows": [{"K", "N", "base_ms", "vp_ms", "frame_vp_ms",
"vp_ratio", "frame_vp_ratio"}, ...]}`` (medians over interleaved repeats; ratios against ``base``
within one run). Random weights: the step's cost does not depend on their values.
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


VARIANTS = {"base": {}, "vp": {"robot_vel": True, "robot_prox": True},
            "frame_vp": {"robot_vel": True, "robot_prox": True, "agent_frame": True}}


def _predictor(options: dict) -> RNNPredictor:
    torch.manual_seed(0)
    cfg = ModelConfig(lookahead=1, use_kind=True, residual_cv=True, **options)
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
    preds = {name: _predictor(opt) for name, opt in VARIANTS.items()}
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
            ms = {x: statistics.median(times[x]) * 1e3 for x in preds}
            row = {"K": k, "N": n, **{f"{x}_ms": round(v, 4) for x, v in ms.items()}}
            row.update({f"{x}_ratio": round(ms[x] / ms["base"], 3) for x in preds if x != "base"})
            rows.append(row)
            print(f"K={k:4d} N={n:3d}  " + "  ".join(f"{x} {v:7.4f} ms" for x, v in ms.items())
                  + "  ratios " + " ".join(f"{row[f'{x}_ratio']:.2f}" for x in preds if x != "base"))
    print("RESULT " + json.dumps({"rows": rows}))


if __name__ == "__main__":
    main()
