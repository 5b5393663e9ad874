"""The planner's decoder step of shipped models on other git revisions and on this checkout, in ONE
process (interleaved, a new random order per repeat), so their ratios hold on a loaded machine.

    PYTHONPATH=. python benchmarks/step_across_revisions.py --cases main:mixed:float32,main:mixed:bfloat16,\
model:vci_sumo:auto,.:mixed:float32,.:mixed:bfloat16,.:vci_sumo:float32,.:vci_sumo:bfloat16 [--k 40 --n 12]

A case is ``REV:DATA:PRECISION``: ``REV`` a git revision of this repository (its ``planner/`` is
extracted with ``git archive`` into a temporary folder and imported under another package name) or
``.`` for this checkout; ``DATA`` a shipped set of that revision (``load_default(1, DATA)``);
``PRECISION`` what that revision's ``load_default`` takes (``auto`` or empty for revisions without
one). Each timed call is one ``step`` of K nodes freshly read from a pool (as the tree steps them).
Prints per case the median thread CPU time of a step and the largest difference of its means from the
first case with the same data (the same model and inputs: a check that the step computes the same
thing). Final line ``RESULT {json}``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import re
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np
import torch


def _import_revision(rev: str, root: Path, tmp: Path):
    """``planner.predictors.defaults`` of revision ``rev``, imported as a package of its own."""
    if rev == ".":
        return importlib.import_module("planner.predictors.defaults")
    name = "planner_" + re.sub(r"\W", "_", rev)
    dest = tmp / name
    archive = tmp / f"{name}.tar"
    subprocess.run(["git", "-C", str(root), "archive", "-o", str(archive), rev, "planner"], check=True)
    with tarfile.open(archive) as tf:
        tf.extractall(tmp / f"{name}_src", filter="data")
    (tmp / f"{name}_src" / "planner").rename(dest)
    for py in dest.rglob("*.py"):
        text = py.read_text()
        py.write_text(re.sub(r"\b(from|import) planner\b", rf"\1 {name}", text))
    if str(tmp) not in sys.path:
        sys.path.insert(0, str(tmp))
    return importlib.import_module(f"{name}.predictors.defaults")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", required=True, help="comma-separated REV:DATA:PRECISION")
    ap.add_argument("--k", type=int, default=40)
    ap.add_argument("--n", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=300)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    root = Path(__file__).resolve().parents[1]
    k, n = args.k, args.n
    rng = np.random.default_rng(0)
    hist = np.cumsum(rng.normal(0.2, 0.05, (n, 20, 2)), axis=1)
    rob = np.cumsum(np.full((20, 2), 0.3), axis=0)
    now = rob[-1] + rng.normal(0, 0.3, (k, 2))
    nxt = now + rng.normal(0, 0.3, (k, 2))
    cases = args.cases.split(",")
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        mods, preds, pools = {}, {}, {}
        for case in cases:
            rev, data, precision = (case.split(":") + ["", ""])[:3]
            if rev not in mods:
                mods[rev] = _import_revision(rev, root, Path(tmp))
            kw = {"precision": precision} if precision else {}
            p = preds[case] = mods[rev].load_default(1, data, **kw)
            pool = p.make_pool(1 + k, p.encode(hist, rob))
            pool.write(np.arange(1, k + 1), p.step(pool.read(np.zeros(k, dtype=np.int64)), now, nxt)[0])
            pools[case] = pool
        cpu = {c: [] for c in cases}
        mus = {}
        shuffle = np.random.default_rng(1)
        with torch.inference_mode():
            for rep in range(10 + args.repeats):
                for i in shuffle.permutation(len(cases)):
                    case = cases[i]
                    states = pools[case].read(np.arange(1, k + 1))
                    c0 = time.thread_time()
                    _, g = preds[case].step(states, now, nxt)
                    c1 = time.thread_time()
                    mus[case] = g.mu
                    if rep >= 10:
                        cpu[case].append(c1 - c0)
    rows = []
    for case in cases:
        data = case.split(":")[1]
        first = next(c for c in cases if c.split(":")[1] == data)
        ms = statistics.median(cpu[case]) * 1e3
        rows.append({"case": case, "step_cpu_ms": round(ms, 4),
                     "max_abs_mu_diff_vs": [first, float(np.abs(mus[case] - mus[first]).max())]})
        print(f"{case:28s} step {ms:7.4f} ms (thread CPU)   max |mu - {first}| {rows[-1]['max_abs_mu_diff_vs'][1]:.1e} m")
    load1 = os.getloadavg()[0]
    print("RESULT " + json.dumps({"K": k, "N": n, "threads": torch.get_num_threads(),
                                  "load_avg_1min": [round(load0, 2), round(load1, 2)], "rows": rows}))


if __name__ == "__main__":
    main()
