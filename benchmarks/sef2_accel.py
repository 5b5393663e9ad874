"""How large the predicted accelerations are that SEF2 weighs: one search tree per response model on a
small synthetic crowd (five walkers near and ahead of the robot, the planner tests' scene), the |a| of every
(node, agent) pair within the social radius (2 m between footprints), where SEF2's factor (1 + w |a|) acts.

    PYTHONPATH=. python benchmarks/sef2_accel.py [--checkpoint CKPT ...] [--iterations 30]

Prints the median, 90th percentile and largest |a| (m/s^2) per model and ends with ``RESULT {json}``.
The disturbance measure counts agent-steps above 0.5 m/s^2 (docs/metrics.md): a model that never
predicts such accelerations cannot tell SEF2 which actions cause them.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's packages

from planner.cost import footprint_gaps  # noqa: E402
from planner.mcts.search import MCTS, SearchConfig  # noqa: E402
from planner.types import PEDESTRIAN, ActionSet, Observation, RobotSpec  # noqa: E402

SPEC = RobotSpec()
ACTIONS = ActionSet.for_robot(1.0, 2.0, 0.2)  # the SUMO robot's action set
AGENTS = [(2.5, 1.5, 0.1, -0.9), (3.5, -2.0, -0.2, 1.0), (5.0, 0.4, -0.6, 0.0), (1.6, -1.1, 0.0, 0.3),
          (7.0, 2.5, 0.0, -1.2)]  # (x, y, vx, vy)
HISTORY = 8


def scene() -> Observation:
    n = len(AGENTS)
    pos = np.array([a[:2] for a in AGENTS], float)
    vel = np.array([a[2:] for a in AGENTS], float)
    hist = pos[:, None, :] - vel[:, None, :] * SPEC.dt * np.arange(HISTORY - 1, -1, -1)[None, :, None]
    robot = np.array([0.0, 0.0, 0.1, 1.2])
    return Observation(t=0.0, robot=robot, goal=np.array([12.0, 1.0]), robot_history=np.tile(robot[:2], (HISTORY, 1)),
                       agent_ids=tuple(f"a{i}" for i in range(n)), agent_kind=np.full(n, PEDESTRIAN, dtype=np.int8),
                       agent_pos=pos, agent_vel=vel, agent_heading=np.zeros(n), agent_size=np.full((n, 2), 0.6),
                       agent_history=hist, robot_spec=SPEC)


def accelerations(predictor, iterations: int) -> np.ndarray:
    """|a| (m/s^2) of every (node, agent) pair within 2 m of the robot in one SEF2 search tree."""
    m = MCTS(predictor, SearchConfig(iterations=iterations, sef="sef2", engine="numpy"), ACTIONS, SPEC)
    m.start(scene(), np.random.default_rng(0))
    for _ in range(iterations):
        if m.iterate() < 0:
            break
    t = m._run.tree
    n = t.size
    a = np.linalg.norm(t.agent_vel[1:n] - t.agent_vel[t.parent[1:n]], axis=-1) / SPEC.dt
    gaps = footprint_gaps(t.robot[1:n], t.agent_mu[1:n], m._run.discs, SPEC)
    return a[gaps <= m._run.weights.d]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", action="append", default=[], help="a response-RNN checkpoint (repeatable)")
    ap.add_argument("--iterations", type=int, default=30)
    args = ap.parse_args(argv)
    from planner.predictors.defaults import load_default
    from planner.registry import load_checkpoint_predictor

    models = [("shipped dt1", load_default(1))]
    models += [(Path(c).name, load_checkpoint_predictor(c, None, "auto")) for c in args.checkpoint]
    result = {}
    for label, pred in models:
        a = accelerations(pred, args.iterations)
        med, p90, top = np.percentile(a, [50, 90, 100])
        result[label] = dict(pairs=int(a.size), median=float(med), p90=float(p90), max=float(top),
                             share_above_0_5=float((a > 0.5).mean()))
        print(f"{label}: {a.size} (node, agent) pairs within 2 m; |a| median {med:.3f}, p90 {p90:.3f}, "
              f"max {top:.3f} m/s^2; above 0.5 m/s^2: {100 * (a > 0.5).mean():.1f} %")
    print("RESULT " + json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
