"""argparse value types shared by the commands (bad values exit with code 2 and one line).

Numbers are checked where they enter: the right type (text that is no number is a usage error), and
finite and inside a documented range (:mod:`sumo_crowd.limits`, docs/limits.md): a value out of it
raises :class:`~sumo_crowd.errors.UserError` naming the option, which ``sumo_crowd.cli.main`` prints
as one line with exit code 2, like every other bad input."""

from __future__ import annotations

import argparse
import math

from sumo_crowd.errors import UserError


def int_at_least(minimum: int, what: str, maximum: int | None = None):
    """An argparse ``type`` accepting integers in [minimum, maximum]; ``what`` names them in the message."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if v < minimum or (maximum is not None and v > maximum):
            raise argparse.ArgumentTypeError(f"expected {what}, got {v}")
        return v

    return parse


def int_in(minimum: int, maximum: int, option: str):
    """Integers in [minimum, maximum] for ``option`` (the range is named in the message)."""
    what = f"an integer in [{minimum}, {maximum}]"

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if not minimum <= v <= maximum:
            raise UserError(f"{option} must be {what}, got {v}")
        return v

    return parse


def float_in(minimum: float, maximum: float, option: str, *, open_low: bool = True, unit: str = ""):
    """Finite floats in (minimum, maximum] (``open_low``) or [minimum, maximum] for ``option``; NaN and
    inf refused."""
    low = "(" if open_low else "["
    what = f"a finite number in {low}{minimum:g}, {maximum:g}]" + (f" {unit}" if unit else "")

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if not math.isfinite(v) or v > maximum or v < minimum or (open_low and v == minimum):
            raise UserError(f"{option} must be {what}, got {text}")
        return v

    return parse


non_negative_int = int_at_least(0, "a non-negative integer")
positive_int = int_at_least(1, "a positive integer")


def add_pedestrians_argument(p) -> None:
    """``--pedestrians striping|reactive``: who moves a SUMO scenario's walkers (default: the scenario's)."""
    from sumo_crowd.worlds.sumo.scenario_schema import PEDESTRIAN_CHOICES

    p.add_argument("--pedestrians", choices=PEDESTRIAN_CHOICES, default=None,
                   help="SUMO walkers' local motion: striping (SUMO's own) or reactive (the calibrated "
                        "vehicle-aware crowd model, docs/crowd.md); default: the scenario's setting")


def add_sef2_weight_argument(p, note: str = "") -> None:
    """``--sef2-accel-weight W``: ``mcts-rnn-sef2``'s weight on the predicted acceleration."""
    from planner.mcts.config import SEF2_ACCEL_WEIGHT_MAX

    p.add_argument("--sef2-accel-weight", type=float_in(0, SEF2_ACCEL_WEIGHT_MAX, "--sef2-accel-weight", open_low=False),
                   help="mcts-rnn-sef2's weight w on the predicted acceleration, U / gap * (1 + w |a|) (default 1, "
                        "the paper's" + note + ")")


def sef2_weight_options(weight: float | None) -> dict:
    """The planner option of ``--sef2-accel-weight``; the paper's default is left out, so the planner
    options (a batch's identity) of runs that never set it stay as they were."""
    from planner.mcts.config import SEF2_ACCEL_WEIGHT_DEFAULT

    return {} if weight is None or weight == SEF2_ACCEL_WEIGHT_DEFAULT else {"sef2_accel_weight": float(weight)}
