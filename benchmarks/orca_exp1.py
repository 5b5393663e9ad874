"""Experiment 1 with confidence intervals: ADE / FDE of response-RNN checkpoints (one per lookahead) and
of constant velocity on the checkpoints' held-out fold, with episode-level bootstrap intervals, and the
aim of the ORCA study: does lookahead dt >= 1 beat "none" by >= 10 % ADE within 2 m of the robot?

    python benchmarks/orca_exp1.py --data TRACKS --checkpoint A B ... [--stride 4] [--boot 2000]

Scored as ``sumo-crowd evaluate-predictor`` scores (``planner.predictors.evaluate``: the same windows
for every model, those with the robot known for the largest lookahead; subsets by the ground-truth
distance to the robot over the predicted steps). Intervals: 95 % percentile bootstrap over held-out
episodes (the windows of one episode are resampled together). ``improvement`` = 1 - ADE(dt) /
ADE(none) on the same resampled episodes. Final line: ``RESULT {json}``.
"""

from __future__ import annotations

import argparse
import json

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", nargs="+", required=True)
    ap.add_argument("--checkpoint", nargs="+", required=True)
    ap.add_argument("--stride", type=int, default=4)
    ap.add_argument("--boot", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    import torch

    from planner.predictors import checkpoint
    from planner.predictors.evaluate import SUBSETS, lookahead_label, predict_means, robot_distance
    from planner.predictors.features import constant_velocity
    from planner.predictors.pipeline import prepare, select
    from planner.predictors.sequences import OBS, PRED

    torch.set_num_threads(1)
    models, tests = {}, set()
    for path in args.checkpoint:
        model, meta = checkpoint.load(path)
        models[model.config.lookahead] = model
        tests.add(tuple(meta["split"]["test"]))
    if len(tests) != 1:
        raise SystemExit("the checkpoints hold out different episodes")
    win, desc = prepare(args.data, stride=args.stride)
    win = select(win, next(iter(tests)))
    max_la = max((la for la in models if la is not None), default=None)
    win = win.subset(win.robot_known(max_la))
    truth = win.agent[:, OBS:].astype(np.float64)
    dist = robot_distance(win)
    episodes, ep_index = np.unique(win.episode, return_inverse=True)
    preds = {"cv": constant_velocity(win.agent[:, :OBS].astype(np.float64), PRED)}
    for la, model in models.items():
        preds[lookahead_label(la)] = predict_means(model, win)
    errors = {}
    for name, p in preds.items():
        e = np.linalg.norm(p - truth, axis=-1)
        errors[name] = (e.mean(axis=1), e[:, -1])

    rng = np.random.default_rng(args.seed)
    weights = rng.multinomial(len(episodes), np.full(len(episodes), 1.0 / len(episodes)), size=args.boot)
    rows, result = [], {"data_hash": desc["hash"], "windows": int(len(win)), "episodes": int(len(episodes)),
                        "stride": args.stride, "boot": args.boot, "subsets": {}}
    for subset, radius in SUBSETS:
        mask = dist <= radius if np.isfinite(radius) else np.ones(len(win), bool)
        counts = np.bincount(ep_index[mask], minlength=len(episodes)).astype(float)
        n_boot = weights @ counts
        out = {"n": int(mask.sum())}
        boot_ade = {}
        for name, (ade, fde) in errors.items():
            s_ade = np.bincount(ep_index[mask], ade[mask], minlength=len(episodes))
            s_fde = np.bincount(ep_index[mask], fde[mask], minlength=len(episodes))
            boot_ade[name] = (weights @ s_ade) / n_boot
            boot_fde = (weights @ s_fde) / n_boot
            out[name] = {"ade": float(ade[mask].mean()), "ade_ci": np.percentile(boot_ade[name], [2.5, 97.5]).tolist(),
                         "fde": float(fde[mask].mean()), "fde_ci": np.percentile(boot_fde, [2.5, 97.5]).tolist()}
        if "none" in boot_ade:
            base = out["none"]["ade"]
            for name in boot_ade:
                if name not in ("none", "cv"):
                    imp = 1.0 - boot_ade[name] / boot_ade["none"]
                    out[name]["improvement_vs_none"] = 1.0 - out[name]["ade"] / base
                    out[name]["improvement_ci"] = np.percentile(imp, [2.5, 97.5]).tolist()
        result["subsets"][subset] = out
        for name in errors:
            r = out[name]
            imp = f"{100 * r['improvement_vs_none']:+.1f} % [{100 * r['improvement_ci'][0]:+.1f}, " \
                  f"{100 * r['improvement_ci'][1]:+.1f}]" if "improvement_vs_none" in r else ""
            rows.append(f"| {subset} | {name} | {out['n']} | {r['ade']:.3f} [{r['ade_ci'][0]:.3f}, {r['ade_ci'][1]:.3f}] "
                        f"| {r['fde']:.3f} [{r['fde_ci'][0]:.3f}, {r['fde_ci'][1]:.3f}] | {imp} |")
    sub2 = result["subsets"].get("2m", {})
    result["aim_dt_ge_1_beats_none_by_10pct_within_2m"] = {
        k: bool(v.get("improvement_vs_none", 0) >= 0.10) for k, v in sub2.items()
        if isinstance(v, dict) and k not in ("none", "cv", "0")}
    print("| subset | model | n | ADE m [95 % CI] | FDE m [95 % CI] | ADE vs none [95 % CI] |")
    print("|---|---|---:|---|---|---|")
    print("\n".join(rows))
    print("RESULT " + json.dumps(result))


if __name__ == "__main__":
    main()
