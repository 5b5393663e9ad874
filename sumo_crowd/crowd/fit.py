"""Calibrating the social force model on the training clips of real data (``sumo-crowd fit-crowd``).

The objective is the replay error of :mod:`sumo_crowd.crowd.replay` on the **training** clips of each
dataset (the folds of ``train``; validation and test clips are never read here): per dataset the mean
ADE over all items plus the mean ADE over its ``2m`` items (the vehicle comes within 2 m), averaged over
the datasets, so that a small dataset and the rare close encounters weigh as much as the crowd at large.
It is minimised by Nelder-Mead over the logarithms of the fitted parameters (``SocialForceParams.FITTED``
and any named extra, all positive, bounded in :data:`BOUNDS`), from the built-in defaults, within
``max_evals`` replays. ``max_items`` subsamples the
items of each dataset (all its ``2m`` items kept, the others drawn with a fixed seed) to bound the time.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from sumo_crowd.crowd.replay import NEAR_M, Items, simulate
from sumo_crowd.crowd.social_force import SocialForce, SocialForceParams

BOUNDS = {
    "tau": (0.05, 5.0), "ped_strength": (0.01, 20.0), "ped_range": (0.02, 2.0), "ped_anisotropy": (0.01, 1.0),
    "veh_strength": (0.01, 30.0), "veh_range": (0.05, 5.0), "veh_ahead": (0.0, 3.0), "veh_lateral": (0.0, 5.0),
    "veh_yield": (0.0, 1.0), "veh_v50": (0.0, 5.0), "veh_behind": (0.0, 1.0), "veh_rest": (0.0, 1.0),
    "ttc_strength": (0.0, 30.0), "ttc_horizon": (0.1, 5.0),
}
EXTRA_START = {"veh_yield": 0.3, "veh_v50": 0.5, "veh_behind": 0.5, "ttc_strength": 1.0, "veh_rest": 0.3}
"""Where a fit starts a parameter whose default is off (0, or 1 for ``veh_behind``): from the off value
the log-space simplex would barely move it (a start of 0 becomes the 1e-3 floor)."""
_FLOOR = 1e-3  # log space needs positive values: bounds of 0 become this


def subsample(items: Items, max_items: int | None, seed: int = 0) -> Items:
    """Per dataset: every ``2m`` item, and the others drawn without replacement up to ``max_items``."""
    if max_items is None:
        return items
    rng = np.random.default_rng(seed)
    near = items.vehicle_distance(items.truth).min(axis=1) <= NEAR_M
    keep = []
    for ds in sorted(set(items.dataset)):
        mine = np.nonzero(items.dataset == ds)[0]
        n_near = mine[near[mine]]
        rest = mine[~near[mine]]
        room = max(0, max_items - len(n_near))
        keep += list(n_near) + list(rng.choice(rest, size=min(room, len(rest)), replace=False))
    return items.subset(np.sort(np.array(keep, dtype=np.int64)))


def objective_parts(params: SocialForceParams, items: Items, near: np.ndarray) -> dict:
    """{dataset: (ADE all, ADE 2m)} of the reactive model with ``params``."""
    err = np.linalg.norm(simulate(SocialForce(params), items) - items.truth, axis=2).mean(axis=1)
    out = {}
    for ds in sorted(set(items.dataset)):
        m = items.dataset == ds
        out[ds] = (float(err[m].mean()), float(err[m & near].mean()) if (m & near).any() else float(err[m].mean()))
    return out


def fit(items: Items, start: SocialForceParams | None = None, max_evals: int = 300, progress=None,
        names: tuple[str, ...] = SocialForceParams.FITTED) -> dict:
    """-> {params, objective, start_objective, evals, seconds, parts}; ``names``: the parameters fitted."""
    from scipy.optimize import minimize

    start = start or SocialForceParams()
    off = SocialForceParams()
    start = replace(start, **{k: v for k, v in EXTRA_START.items() if k in names and getattr(start, k) == getattr(off, k)})
    if not names or any(n not in BOUNDS for n in names):
        raise ValueError(f"fitted parameters must be among {', '.join(BOUNDS)}, got {list(names)}")
    near = items.vehicle_distance(items.truth).min(axis=1) <= NEAR_M
    lo = np.log([max(BOUNDS[k][0], _FLOOR) for k in names])
    hi = np.log([BOUNDS[k][1] for k in names])
    x0 = np.clip(np.log(np.maximum([getattr(start, k) for k in names], _FLOOR)), lo, hi)
    start = replace(start, **{k: float(np.exp(v)) for k, v in zip(names, x0)})
    calls = {"n": 0, "best": np.inf}
    t0 = time.perf_counter()

    def score(p: SocialForceParams) -> float:
        parts = objective_parts(p, items, near)
        return float(np.mean([a + b for a, b in parts.values()]))

    def f(z):
        z = np.clip(z, lo, hi)
        v = score(replace(start, **{k: float(np.exp(c)) for k, c in zip(names, z)}))
        calls["n"] += 1
        if v < calls["best"]:
            calls["best"] = v
            if progress:
                progress(f"eval {calls['n']}: objective {v:.4f} ({time.perf_counter() - t0:.0f} s)")
        return v

    start_obj = score(start)
    res = minimize(f, x0, method="Nelder-Mead", options={"maxfev": max_evals, "xatol": 1e-3, "fatol": 1e-4,
                                                          "initial_simplex": _simplex(x0, lo, hi)})
    best = replace(start, **{k: float(np.exp(c)) for k, c in zip(names, np.clip(res.x, lo, hi))})
    return {"params": best, "objective": score(best), "start_objective": start_obj, "evals": calls["n"],
            "seconds": time.perf_counter() - t0, "parts": objective_parts(best, items, near)}


def _simplex(x0, lo, hi, step: float = 0.5) -> np.ndarray:
    """Nelder-Mead's first simplex: each parameter scaled by e^0.5 (inwards at a bound)."""
    pts = [x0]
    for i in range(len(x0)):
        x = x0.copy()
        x[i] = x[i] + step if x[i] + step <= hi[i] else x[i] - step
        pts.append(np.clip(x, lo, hi))
    return np.array(pts)
