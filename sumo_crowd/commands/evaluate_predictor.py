"""`sumo-crowd evaluate-predictor`: ADE/FDE of response-RNN checkpoints vs constant velocity (Experiment 1)."""

from __future__ import annotations

import sys
from pathlib import Path

from sumo_crowd.commands.argtypes import positive_int
from sumo_crowd.errors import UserError


def register(subparsers) -> None:
    p = subparsers.add_parser("evaluate-predictor", help="ADE/FDE of predictor checkpoints vs constant velocity",
                              description=__doc__)
    p.add_argument("--checkpoint", nargs="+", default=None, metavar="CKPT",
                   help="checkpoint(s) (CKPT.pt + CKPT.json), one per lookahead; default: the shipped models")
    p.add_argument("--data", nargs="+", default=["dut"], metavar="PATH",
                   help="Parquet track files/folders, 'dut' or a VCI DUT folder (default: dut)")
    p.add_argument("--out", required=True, metavar="DIR", help="writes metrics.csv, metrics.md, fig_ade_fde.png")
    p.add_argument("--all", action="store_true",
                   help="evaluate on every clip of --data (data the models never saw) instead of the held-out fold")
    p.add_argument("--dut-dir", default=None, help="VCI DUT folder used for 'dut'")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--stride", type=positive_int, default=1,
                   help="window stride in steps (default 1: every window; larger for big data sets)")
    p.set_defaults(func=run)


def run(args) -> int:
    import torch

    from planner.predictors import checkpoint, defaults
    from planner.predictors.evaluate import evaluate_models, to_markdown, write_outputs
    from planner.predictors.pipeline import prepare, select

    torch.set_num_threads(max(1, args.threads))
    paths = args.checkpoint
    if not paths:
        paths = [defaults.default_path(la) for la in defaults.available()]
        if not paths:
            raise UserError(f"no shipped checkpoints in {defaults.MODELS_DIR}; pass --checkpoint")
    models, metas = {}, []
    for p in paths:
        try:
            model, meta = checkpoint.load(p)
        except checkpoint.CheckpointError as exc:
            raise UserError(str(exc)) from None
        la = model.config.lookahead
        if la in models:
            raise UserError(f"two checkpoints with lookahead {la if la is not None else 'none'}: give one per lookahead")
        models[la] = model
        metas.append((Path(p), meta))
    try:
        win, desc = prepare(args.data, args.dut_dir, stride=args.stride)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    scope = "all clips of the data"
    if not args.all:
        present = set(win.clips)
        tests = {tuple(sorted(set(m.get("split", {}).get("test", [])) & present)) for _, m in metas}
        if len(tests) != 1:
            raise UserError("the checkpoints hold out different clips of this data: evaluate them separately or use --all")
        test = list(next(iter(tests)))
        if not test:
            raise UserError("--data holds none of the checkpoints' held-out clips; use --all for data the models never saw")
        win = select(win, test)
        scope = f"the held-out fold ({len(test)} clips)"
    df = evaluate_models(models, win)
    if df.n.max() == 0:
        raise UserError("no window has the robot's positions for all lookaheads evaluated")
    title = f"Predictor ADE/FDE on {scope}, data {desc['hash']}"
    out = write_outputs(df, Path(args.out), title)
    print(to_markdown(df))
    print(f"wrote {out['csv']}, {out['md']}, {out['png']}", file=sys.stderr)
    return 0
