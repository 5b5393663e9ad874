"""First-call cost of the MCTS tree's compiled kernels: cold (nothing cached), cached, and uncached.

    PYTHONPATH=. python benchmarks/kernel_compile.py [--repeats 2]

Each figure is a fresh Python process that imports the planner, builds an ``MCTS`` with the numba engine
and runs its first search (K=8, 3 iterations, two pedestrians and a car: every kernel runs), timed from
before ``import numba``:

* ``cold``: an empty cache folder (``NUMBA_CACHE_DIR``): every kernel is compiled and written there;
* ``cached``: the same folder again: the kernels are loaded from it;
* ``uncached``: no cache folder can be found (numba's cache locators restricted to one that never
  applies, as on a read-only install without a writable home): :func:`planner.compiled.jit` compiles
  without a cache; the process must still work.

Also the numpy engine's first search in the same kind of process, numba not imported (the baseline a
user sees without the kernels). Reports CPU seconds (``process_time``, what the compile costs; robust to load) and wall seconds.
Final line: ``RESULT {json}``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

CHILD = r"""
import json, time, sys
c0, w0 = time.process_time(), time.perf_counter()
UNCACHED = []
if sys.argv[1] == "numba":
    import numba  # noqa: F401
    from planner.compiled import UNCACHED
import numpy as np
from planner.mcts.search import MCTS, SearchConfig
from planner.types import PEDESTRIAN, VEHICLE, ActionSet, Observation, RobotSpec
c_import, w_import = time.process_time() - c0, time.perf_counter() - w0
spec = RobotSpec()
pos = np.array([[3.0, 1.0], [4.0, -1.5], [6.0, 2.5]])
vel = np.array([[0.0, -1.0], [-0.3, 0.8], [-3.0, -0.5]])
hist = pos[:, None, :] - vel[:, None, :] * 0.2 * np.arange(7, -1, -1)[None, :, None]
obs = Observation(t=0.0, robot=np.array([0.0, 0.0, 0.0, 1.0]), goal=np.array([12.0, 0.0]),
                  robot_history=np.zeros((8, 2)), agent_ids=("a", "b", "c"),
                  agent_kind=np.array([PEDESTRIAN, PEDESTRIAN, VEHICLE], np.int8), agent_pos=pos, agent_vel=vel,
                  agent_heading=np.arctan2(vel[:, 1], vel[:, 0]), agent_size=np.array([[0.6, 0.6], [0.6, 0.6], [4.5, 1.8]]),
                  agent_history=hist, robot_spec=spec)
from planner.predictors.constant_velocity import ConstantVelocityPredictor
m = MCTS(ConstantVelocityPredictor(), SearchConfig(k=8, iterations=3, engine=sys.argv[1]), ActionSet.for_robot(1.0, 2.0, 0.2), spec)
res = m.search(obs, np.random.default_rng(0))
print(json.dumps({"cpu_s": time.process_time() - c0, "wall_s": time.perf_counter() - w0, "import_cpu_s": c_import,
                  "import_wall_s": w_import, "uncached_kernels": len(UNCACHED), "nodes": res.nodes_expanded}))
"""


def run(engine: str, env: dict) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, engine], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2, help="cold/cached pairs (each with a fresh cache folder)")
    args = ap.parse_args(argv)
    base = dict(os.environ)
    base["PYTHONPATH"] = os.pathsep.join([os.getcwd()] + ([base["PYTHONPATH"]] if base.get("PYTHONPATH") else []))
    rows = {"cold": [], "cached": [], "uncached": [], "numpy": []}
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory() as d:
            env = dict(base, NUMBA_CACHE_DIR=d)
            rows["cold"].append(run("numba", env))
            rows["cached"].append(run("numba", env))
        rows["uncached"].append(run("numba", dict(base, NUMBA_CACHE_LOCATOR_CLASSES="ZipCacheLocator")))
        rows["numpy"].append(run("numpy", base))
    for name, rs in rows.items():
        cpu = sorted(r["cpu_s"] for r in rs)
        wall = sorted(r["wall_s"] for r in rs)
        print(f"{name:9s} cpu {cpu} s, wall {wall} s (of which imports: cpu {rs[0]['import_cpu_s']:.2f} s)",
              file=sys.stderr)
    summary = {name: {"cpu_s_min": round(min(r["cpu_s"] for r in rs), 2), "wall_s_min": round(min(r["wall_s"] for r in rs), 2),
                      "uncached_kernels": rs[0]["uncached_kernels"]} for name, rs in rows.items()}
    print("RESULT " + json.dumps({"load_1min": round(os.getloadavg()[0], 2), "first_search": summary}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
