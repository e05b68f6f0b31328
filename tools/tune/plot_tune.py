#!/usr/bin/env python3
"""Plot of `stickslip tune --out DIR`: the objective of every evaluation and the best so far,
and each parameter against the evaluation (DIR/history.csv -> DIR/search.png)."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plot"))
from pngsave import save_png  # noqa: E402


def main(out):
    with open(os.path.join(out, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_tune: {out}/history.csv has no evaluations")
    keys = [k for k in rows[0] if k not in ("evaluation", "phase", "estimate_period", "cost")]
    n = [int(r["evaluation"]) for r in rows]
    cost = [float(r["cost"]) for r in rows]
    best, b = [], float("inf")
    for c in cost:
        b = min(b, c)
        best.append(b)
    fig, axes = plt.subplots(1 + len(keys), 1, figsize=(9, 2.2 * (1 + len(keys))), sharex=True)
    est = [r["estimate_period"] == "1" for r in rows]
    axes[0].scatter(n, cost, s=10, c=["tab:red" if e else "tab:blue" for e in est],
                    label="evaluation (red: period estimated online)" if any(est) else "evaluation")
    axes[0].plot(n, best, "k-", lw=1, label="best so far")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("objective")
    axes[0].legend(fontsize=8)
    for ax, k in zip(axes[1:], keys):
        v = [float(r[k]) for r in rows]
        ax.scatter(n, v, s=8, c="tab:gray")
        ax.set_ylabel(k)
        pos = [x for x in v if x > 0]
        if pos and max(pos) >= 30 * min(pos):  # searched on a log scale (weights, noise)
            ax.set_yscale("log")
    axes[-1].set_xlabel("evaluation")
    fig.suptitle("stickslip tune: DIRECT-L then BOBYQA (in-process eval)")
    fig.tight_layout()
    save_png(fig, os.path.join(out, "search.png"), 100)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/tune")
