"""``sumo-crowd report``: Table 1, figures and trajectory pictures of a batch results directory."""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "report", help="write report.md + self-contained report.html (Table 1, figures) of a batch",
        description="Compare the planners of a `sumo-crowd batch` results directory: one row per planner "
        "and Table 1 per scenario with 95%% confidence intervals, the paper's results beside ours, every "
        "collision and near miss with a picture of its last 3 s, outcome/path/planning-time/disturbance figures, "
        "trajectory pictures over the SUMO network, and the predictor validation when present.",
    )
    p.add_argument("results", metavar="DIR", help="a `sumo-crowd batch` results directory")
    p.add_argument("--out", help="report directory (default DIR/report)")
    p.add_argument("--predictor-dir", help="an `evaluate-predictor` output directory (default: DIR/predictor if present)")
    p.add_argument("--reference", metavar="PATH",
                   help="the authors' per-episode CSVs (their crowdnav-results folder) to compare with, read from there")
    p.set_defaults(func=main)


def main(args) -> int:
    from sumo_crowd.report import build_report

    md, page = build_report(args.results, args.out, predictor_dir=args.predictor_dir, reference_dir=args.reference)
    print(f"wrote {md} and {page}")
    return 0
