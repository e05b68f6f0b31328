#!/usr/bin/env python3
"""Plot columns of a CSV time series to a PNG.

usage: plot_timeseries.py CSV PNG --title T --panel "bit_speed,top_drive_speed:rad/s" \
                          [--panel "surface_torque:N m"] [--label "name"]...
Several CSVs may be given (CSV1,CSV2 with --label per file) to overlay runs.
"""
import argparse
import csv
import os
import sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngsave import save_png  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_timeseries: {path}: no rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--title", default="")
    ap.add_argument("--panel", action="append", required=True,
                    help="comma-separated columns, then :unit")
    ap.add_argument("--label", action="append", default=[])
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = a.csv.split(",")
    data = [read(f) for f in files]
    labels = a.label if len(a.label) == len(files) else [""] * len(files)
    fig, axes = plt.subplots(len(a.panel), 1, sharex=True, figsize=(9, 2.6 * len(a.panel)),
                             squeeze=False)
    for ax, spec in zip(axes[:, 0], a.panel):
        cols, _, unit = spec.partition(":")
        for d, lab in zip(data, labels):
            for c in cols.split(","):
                if c not in d:
                    sys.exit(f"plot_timeseries: no column {c!r}; have {', '.join(d)}")
                ax.plot(d["t"], d[c], lw=1, label=(lab + " " + c).strip())
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    if a.title:
        axes[0, 0].set_title(a.title)
    fig.tight_layout()
    save_png(fig, a.png, 110)


if __name__ == "__main__":
    main()
