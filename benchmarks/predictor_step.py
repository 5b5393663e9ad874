"""Time one batched decoder step of the response-RNN predictor for K nodes x N agents, per shipped model,
precision and engine, beside its two gate products alone, the bare 2-layer ``nn.LSTM`` call on the same
batch and the matrix-product peak of this CPU.

    PYTHONPATH=. python benchmarks/predictor_step.py [--data mixed,vci_sumo] [--repeats 200] [--threads 1]
        [--precisions float32,bfloat16] [--engines numba,torch] [--ks 1,10,40,160] [--ns 2,6,12]

``--data``: the shipped dt1 models to time (``load_default(1, data)``), by default the issue-3 planner
model (``mixed``: relative robot position only), the issue-10 one (``vci_sumo``: robot velocity and
close-range inputs, agent heading frames) and the ORCA world's default (``orca``:
``sumo_crowd/models/orca_mixed_dt1``, dt 0.25 s; ``orca_social``: ``orca_mixed_social_dt1``, which also
sees its neighbours in the encoder), interleaved in one run. ``--engines``: how the step's
pointwise work runs (``numba``: the compiled passes, the default; ``torch``: the issue-9 torch passes).
Per cell and (model, precision, engine), keys ``<what>_<data>``, with ``_bf16`` appended for bfloat16 and
``_torch`` for the torch engine: ``step_ms`` (one ``RNNPredictor.step``, chained on its own output as a
rollout does; ``step_cpu_ms``: the same step's thread CPU time, which a loaded machine's preemptions do not
inflate), ``cycle_ms`` (``pool.read`` of K random nodes + step + ``pool.write`` of K new nodes: what the tree
pays per batch), ``gflops`` (the step's multiply-adds / step time), ``step_vs_raw`` (over ``raw_ms``, the
bare float32 ``nn.LSTM`` decoder call, the old hot path's core), ``step_vs_gates`` / ``step_cpu_vs_gates``
(over ``gates_ms`` / ``gates_cpu_ms`` of the same model and precision: the step's own two gate products,
``torch.mm`` on its workspace's buffers, timed alone in the same loop: the issue-25 aim is <= 1.5 at the
precision ``auto`` picks), and for every model after the first ``step_ratio_<data>`` /
``step_cpu_ratio_<data>`` (its step's wall / CPU time over the first model's).
``encode_ms_<data>`` (one ``RNNPredictor.encode`` of the N agents' 20-step histories, once per decision,
first precision and engine; ``encode_ratio_<data>`` over the first model's). ``peak``: a 480x128x256
matrix product (one fused gate product at K=40, N=12) in float32 and bfloat16.
Times are medians over interleaved repeats (a new random order each repeat), so the ratios are within one
run. Both precisions are timed by default: ``auto`` (printed as ``auto_precision``) picks bfloat16 only
where the CPU multiplies it natively, and an emulated bfloat16 step is slow (~40 ms at K=40, N=12 on an
AVX2 CPU: use few ``--repeats`` there). Final line: ``RESULT {json}``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np
import torch

from planner.predictors.precision import resolve
from planner.predictors.response_rnn import ModelConfig, ResponseRNN
from planner.predictors.rnn_predictor import RNNPredictor


WORLD_MODELS = {"orca": "orca_mixed_dt1", "orca_social": "orca_mixed_social_dt1"}
"""``--data`` names of models shipped with a world (``sumo_crowd/models``): ``orca`` is the ORCA world's default,
``orca_social`` the issue-22 dt1 model (agent frame, robot velocity and close range, neighbour features)."""


def build_model(data: str) -> tuple[ResponseRNN, str]:
    try:
        if data in WORLD_MODELS:
            from planner.predictors.checkpoint import load
            from sumo_crowd.models import MODELS_DIR

            return load(MODELS_DIR / WORLD_MODELS[data])[0], f"shipped checkpoint (sumo_crowd/models/{WORLD_MODELS[data]})"
        from planner.predictors.defaults import load_default

        return load_default(1, data).model, f"shipped checkpoint (load_default(1, {data!r}))"
    except Exception as e:  # noqa: BLE001 - no shipped checkpoint: same architecture, random weights
        torch.manual_seed(0)
        return ResponseRNN(ModelConfig(lookahead=1)), f"FRESHLY INITIALISED RNN ({e})"


def step_flops(cfg: ModelConfig, b: int) -> float:
    """Multiply-adds x 2 of one fused step for b sequences (embedding, LSTM layers, head)."""
    h, e = cfg.hidden, cfg.embed
    k_in = cfg.in_dim + 1
    lstm = (e + 1 + h) + (cfg.layers - 1) * (2 * h + 1)
    return 2.0 * b * (k_in * e + lstm * 4 * h + h * 5)


def median_ms(fn, repeats: int) -> float:
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts) * 1e3


def encode_ms(preds: dict, hist: np.ndarray, rob: np.ndarray, repeats: int) -> dict:
    """Median wall ms of one ``RNNPredictor.encode`` (what a decision pays once, before its tree) per
    predictor, the predictors interleaved in a new random order each repeat."""
    times, rng = {key: [] for key in preds}, np.random.default_rng(1)
    keys = list(preds)
    with torch.inference_mode():
        for key in keys:
            preds[key].encode(hist, rob)
        for _ in range(repeats):
            for i in rng.permutation(len(keys)):
                t0 = time.perf_counter()
                preds[keys[i]].encode(hist, rob)
                times[keys[i]].append(time.perf_counter() - t0)
    return {key: statistics.median(t) * 1e3 for key, t in times.items()}


def matmul_peak(dtype: torch.dtype, repeats: int) -> tuple[float, float]:
    a, w = torch.randn(480, 128).to(dtype), torch.randn(128, 256).to(dtype)
    out = torch.empty(480, 256, dtype=dtype)
    for _ in range(20):
        torch.mm(a, w, out=out)
    ms = median_ms(lambda: torch.mm(a, w, out=out), repeats)
    return ms, 2 * 480 * 128 * 256 / ms / 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--precisions", default="float32,bfloat16", help="comma-separated")
    ap.add_argument("--engines", default="numba,torch", help="comma-separated: numba (compiled passes), torch")
    ap.add_argument("--ks", default="1,10,40,160")
    ap.add_argument("--ns", default="2,6,12")
    ap.add_argument("--data", default="mixed,vci_sumo,orca", help="comma-separated shipped sets (their dt1 models)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    precisions, engines = args.precisions.split(","), args.engines.split(",")
    sets = args.data.split(",")
    models = {d: build_model(d) for d in sets}
    source = {d: src for d, (_, src) in models.items()}
    preds = {(d, p, e): RNNPredictor(models[d][0], precision=p, engine=e) for d in sets for p in precisions for e in engines}
    model = models[sets[0]][0]
    cfg = model.config  # every shipped model has the same LSTM shape (asserted below)
    assert all(m.config.hidden == cfg.hidden and m.config.layers == cfg.layers for m, _ in models.values())
    rng = np.random.default_rng(0)
    load0 = os.getloadavg()[0]
    rows = []
    for k in (int(x) for x in args.ks.split(",")):
        for n in (int(x) for x in args.ns.split(",")):
            hist = np.cumsum(rng.normal(0.2, 0.05, (n, 20, 2)), axis=1)
            rob = np.cumsum(np.full((20, 2), 0.3), axis=0)
            now = rob[-1] + rng.normal(0, 0.3, (k, 2))
            nxt = now + rng.normal(0, 0.3, (k, 2))
            cap = 1 + 9 * k
            cells = {}
            for p, pred in preds.items():
                pool = pred.make_pool(cap, pred.encode(hist, rob))
                pool.write(np.arange(1, k + 1), pred.step(pool.read(np.zeros(k, dtype=np.int64)), now, nxt)[0])
                reads = rng.integers(0, k + 1, size=(64, k))
                box = {"s": pool.read(np.arange(1, k + 1)), "j": 0}

                def chained(pred=pred, box=box):
                    box["s"] = pred.step(box["s"], now, nxt)[0]

                def cycle(pred=pred, pool=pool, box=box, reads=reads):
                    j = box["j"] = (box["j"] + 1) % 64
                    s, _ = pred.step(pool.read(reads[j]), now, nxt)
                    pool.write(np.arange(1 + k * (1 + j % 8), 1 + k * (2 + j % 8)), s)

                cells[p] = (chained, cycle, box, pool)
            gates = {}  # per (model, precision): the step's two gate products alone, on its own buffers
            for d, p, e in preds:
                if (d, p) not in gates:
                    pool = cells[d, p, e][3]
                    v, dec = pool.ws.views(k * n), pool.decoder

                    def both(v=v, dec=dec):
                        for w, x_in in zip(dec.w_layers, v.layer_in):
                            torch.mm(x_in, w, out=v.z)

                    gates[d, p] = both
            lstm = model.decoder
            x = torch.randn(1, k * n, cfg.embed)
            h, c = torch.randn(cfg.layers, k * n, cfg.hidden), torch.randn(cfg.layers, k * n, cfg.hidden)
            times = {p: ([], [], []) for p in preds}
            gate_t = {g: ([], []) for g in gates}
            raw_t = []
            order, shuffle = list(cells) + list(gates), np.random.default_rng(k * 1000 + n)
            with torch.inference_mode():
                for _ in range(10):
                    lstm(x, (h, c))
                    for chained, cycle, box, pool in cells.values():
                        cycle()
                        box["s"] = pool.read(np.arange(1, k + 1))
                        chained()
                for _ in range(args.repeats):
                    # a new order each repeat: a fixed order can alias with the scheduler's time slices
                    # on a loaded machine (parking its preemptions in one cell's wall time), and makes
                    # each predictor pay for the caches its predecessor left
                    for i in shuffle.permutation(len(order)):
                        p = order[i]
                        if p in gates:
                            t0, c0 = time.perf_counter(), time.thread_time()
                            gates[p]()
                            c1, t1 = time.thread_time(), time.perf_counter()
                            gate_t[p][0].append(t1 - t0)
                            gate_t[p][1].append(c1 - c0)
                            continue
                        chained, cycle, box, pool = cells[p]
                        t0, c0 = time.perf_counter(), time.thread_time()
                        chained()
                        c1, t1 = time.thread_time(), time.perf_counter()
                        cycle()
                        t2 = time.perf_counter()
                        box["s"] = pool.read(np.arange(1, k + 1))  # fresh states: no drift over repeats
                        times[p][0].append(t1 - t0)
                        times[p][1].append(t2 - t1)
                        times[p][2].append(c1 - c0)
                    t0 = time.perf_counter()
                    lstm(x, (h, c))
                    raw_t.append(time.perf_counter() - t0)
            raw = statistics.median(raw_t) * 1e3
            row = {"K": k, "N": n, "raw_ms": round(raw, 4)}
            step = {}
            for (d, p), (gt, gc) in gate_t.items():
                g_ms, g_cpu = statistics.median(gt) * 1e3, statistics.median(gc) * 1e3
                tag = f"_{d}" + ("" if p == "float32" else "_bf16")
                row.update({f"gates_ms{tag}": round(g_ms, 4), f"gates_cpu_ms{tag}": round(g_cpu, 4)})
            for (d, p, e), pred in preds.items():
                s, cy, cpu = step[d, p, e] = tuple(statistics.median(t) * 1e3 for t in times[d, p, e])
                gtag = f"_{d}" + ("" if p == "float32" else "_bf16")
                tag = gtag + ("" if e == "numba" else f"_{e}")
                row.update({f"step_ms{tag}": round(s, 4), f"step_cpu_ms{tag}": round(cpu, 4), f"cycle_ms{tag}": round(cy, 4),
                            f"gflops{tag}": round(step_flops(pred.config, k * n) / s / 1e6, 1),
                            f"step_vs_raw{tag}": round(s / raw, 3),
                            f"step_vs_gates{tag}": round(s / row[f"gates_ms{gtag}"], 3),
                            f"step_cpu_vs_gates{tag}": round(cpu / row[f"gates_cpu_ms{gtag}"], 3)})
                if d != sets[0]:
                    row[f"step_ratio{tag}"] = round(s / step[sets[0], p, e][0], 3)
                    row[f"step_cpu_ratio{tag}"] = round(cpu / step[sets[0], p, e][2], 3)
            enc = encode_ms({d: preds[d, precisions[0], engines[0]] for d in sets}, hist, rob, max(5, args.repeats // 10))
            for d in sets:
                row[f"encode_ms_{d}"] = round(enc[d], 4)
                if d != sets[0]:
                    row[f"encode_ratio_{d}"] = round(enc[d] / enc[sets[0]], 3)
            rows.append(row)
            print("  ".join(f"{key} {val}" for key, val in row.items()))
    peak = {}
    for name, dt in (("float32", torch.float32), ("bfloat16", torch.bfloat16)):
        ms, gf = matmul_peak(dt, args.repeats)
        peak[name] = {"ms": round(ms, 4), "gflops": round(gf, 1)}
    load1 = os.getloadavg()[0]
    print(f"matmul 480x128x256 peak: {peak}; model {source}; threads {torch.get_num_threads()}; load {load0:.2f}->{load1:.2f}")
    print("RESULT " + json.dumps({"threads": torch.get_num_threads(), "precisions": precisions, "engines": engines,
                                  "auto_precision": resolve("auto"), "models": source,
                                  "peak_480x128x256": peak, "load_avg_1min": [round(load0, 2), round(load1, 2)], "rows": rows}))


if __name__ == "__main__":
    main()
