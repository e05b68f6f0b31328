#!/usr/bin/env python3
"""Plots of a `stickslip commission` run, drawn from the CSV files it wrote into DIR.

    python3 plot_commission.py DIR

hankel.png: empirical and linear Hankel singular values; caseN.png: bit speed and surface torque
of the full model against the reduced ones on validation case N (thesis Fig. 3.7-3.9).
Exit status 2 when matplotlib is missing (the commission then only warns).
"""
import csv
import glob
import os
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plot"))
from pngsave import save_png  # noqa: E402

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed", file=sys.stderr)
    sys.exit(2)


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, data = rows[0], rows[1:]
    cols = {h: [] for h in head}
    for r in data:
        for h, v in zip(head, r):
            cols[h].append(float(v) if v != "" else float("nan"))
    return head, cols


def hankel(d):
    head, c = read(os.path.join(d, "hankel.csv"))
    n = min(40, len(c["index"]))
    fig, ax = plt.subplots(figsize=(7, 4))
    for key, style in (("empirical", "o-"), ("linear", "x--")):
        ys = [v if v > 0 else float("nan") for v in c[key][:n]]
        ax.semilogy(c["index"][:n], ys, style, label=key + (" Gramians" if key == "empirical" else " (Lyapunov)"), ms=4)
    ax.set_xlabel("balanced state")
    ax.set_ylabel("Hankel singular value")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_png(fig, os.path.join(d, "hankel.png"), 110)
    plt.close(fig)


def case(path, title):
    head, c = read(path)
    labels = [h[:-4] for h in head if h.endswith(" bit") and not h.startswith("full")]
    show = [l for l in labels if l.startswith("chosen")]
    for want in ("truncation, r = 1", "truncation, r = 4", "truncation, r = 10"):
        show += [l for l in labels if l.endswith(want) and l.startswith("empirical")]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    t = c["t"]
    a1.plot(t, c["full_bit"], "k", lw=2, label="full (86 states)" if len(head) else "full")
    a1.plot(t, c["u"], color="0.6", lw=1, ls=":", label="top-drive command")
    for l in show:
        a1.plot(t, c[l + " bit"], lw=1.2, label=l)
    lo = min(v for v in c["full_bit"] if v == v)
    hi = max(v for v in c["full_bit"] if v == v)
    span = max(hi - lo, 1.0)
    a1.set_ylim(lo - 0.5 * span, hi + 0.5 * span)
    a1.set_ylabel("bit speed [rad/s]")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=7, loc="best")
    a1.set_title(title)
    a2.plot(t, c["full_torque"], "k", lw=2, label="full")
    for l in show[:1]:
        a2.plot(t, c[l + " torque"], lw=1.2, label=l)
    a2.set_ylabel("surface torque [N m]")
    a2.set_xlabel("t [s]")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=7)
    fig.tight_layout()
    save_png(fig, path[:-4] + ".png", 110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(1)
    d = sys.argv[1]
    hankel(d)
    titles = {}
    rp = os.path.join(d, "report.md")
    if os.path.exists(rp):
        for line in open(rp):
            if line.startswith("![") and "](case" in line:
                name, file = line[2:].split("](")
                titles[file.split(")")[0].replace(".png", ".csv")] = name
    for p in sorted(glob.glob(os.path.join(d, "case*.csv"))):
        case(p, titles.get(os.path.basename(p), os.path.basename(p)))


if __name__ == "__main__":
    main()
