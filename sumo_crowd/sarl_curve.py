"""The SARL learning curve: validation success / collision / timeout rates and mean discounted reward
per checkpoint (matplotlib, no display needed)."""

from __future__ import annotations

import math


def plot_curve(curve: list[dict], path, title: str = "SARL training") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = [p for p in curve if "success" in p]
    x = [int(p["rl_episode"]) for p in pts]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6))
    for key, style in (("success", "-o"), ("collision", "-s"), ("timeout", "-^")):
        a.plot(x, [100.0 * p[key] for p in pts], style, label=key, markersize=3)
    a.set_xlabel("RL episodes (0 = after imitation learning)")
    a.set_ylabel("% of validation episodes")
    a.set_ylim(-2, 102)
    a.legend(loc="center right")
    a.grid(alpha=0.3)
    b.plot(x, [p["reward"] if p.get("reward") is not None else math.nan for p in pts], "-o", color="C3", markersize=3)
    b.set_xlabel("RL episodes")
    b.set_ylabel("mean discounted reward")
    b.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110, format="png")
    plt.close(fig)
