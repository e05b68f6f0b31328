#!/usr/bin/env python3
"""Plots for `stickslip eval --out DIR`: one figure per scenario and slew limit (bit speed true
and estimated, top-drive speed, surface torque; one colour per controller) and the slew sweep
(cure time against slew limit, one curve per controller) and the cure against the switch-on
phase."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plot"))
from pngsave import save_png  # noqa: E402

COLORS = {"stiff-pi": "tab:gray", "softspeed": "tab:orange", "impedance": "tab:green",
          "linear-mpc": "tab:purple", "nmpc": "tab:blue"}


def slug(s):
    rep = {"+": "plus", "-": "minus", "%": "pct"}
    return "".join(rep.get(c, c if c.isalnum() else "_") for c in s)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main(out):
    summary = read_csv(os.path.join(out, "summary.csv"))
    groups = {}
    for r in summary:
        if r["set"] in ("sweep", "phases"):
            continue
        groups.setdefault((r["scenario"], r["slew"]), []).append(r["controller"])
    for (scen, slew), ctls in groups.items():
        fig, ax = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
        for c in ctls:
            fn = os.path.join(out, "traces", "%s_s%s_%s.csv" % (slug(scen), slew, c))
            if not os.path.exists(fn):
                continue
            rows = read_csv(fn)
            t = [float(r["t"]) for r in rows]
            col = COLORS.get(c, None)
            ax[0].plot(t, [float(r["bit_speed"]) for r in rows], color=col, label=c, lw=1)
            est = [float(r["bit_speed_est"]) for r in rows]
            if any(e == e for e in est):
                ax[0].plot(t, est, color=col, ls="--", lw=0.8, label=c + " (estimate)")
            ax[1].plot(t, [float(r["top_drive_speed"]) for r in rows], color=col, lw=1, label=c)
            ax[2].plot(t, [float(r["surface_torque"]) for r in rows], color=col, lw=1, label=c)
        rows = read_csv(fn)
        ax[0].plot([float(r["t"]) for r in rows], [float(r["target"]) for r in rows], "k:",
                   lw=1, label="target")
        ax[0].set_ylabel("bit speed [rad/s]")
        ax[1].set_ylabel("top-drive speed [rad/s]")
        ax[2].set_ylabel("surface torque [N m]")
        ax[2].set_xlabel("t [s]")
        ax[0].legend(fontsize=7, ncol=3)
        ax[0].set_title("%s, slew limit %s rad/s$^2$ (full-order plant)" % (scen, slew))
        for a in ax:
            a.grid(alpha=0.3)
        fig.tight_layout()
        save_png(fig, os.path.join(out, "%s_s%s.png" % (slug(scen), slew)), 110)
        plt.close(fig)
    sweep = [r for r in summary if r["set"] == "sweep"]
    if sweep:
        cure_plot(sweep, lambda r: float(r["slew"]), "slew limit [rad/s$^2$]",
                  "Cure time against the slew limit, thesis-1200m full-order plant",
                  os.path.join(out, "sweep_cure_vs_slew.png"), log_x=True)
    phases = [r for r in summary if r["set"] == "phases"]
    if phases:
        # scenario names are "cure on at T s"
        cure_plot(phases, lambda r: float(r["scenario"].split()[3]),
                  "switch-on time [s] (one stick-slip period)",
                  "Cure at 10 rad/s$^2$ against the switch-on phase, thesis-1200m",
                  os.path.join(out, "cure_vs_phase.png"), log_x=False)


def cure_plot(rows, x_of, xlabel, title, path, log_x):
    """Cure time against x, one curve per controller; x marks runs that never cured."""
    fig, ax = plt.subplots(figsize=(8, 5))
    ctls = []
    for r in rows:
        if r["controller"] not in ctls:
            ctls.append(r["controller"])
    top = max([float(r["settle_s"]) for r in rows] + [1.0]) * 1.15
    for c in ctls:
        rs = sorted([r for r in rows if r["controller"] == c], key=x_of)
        xs = [x_of(r) for r in rs]
        ys = [float(r["settle_s"]) if float(r["settle_s"]) >= 0 else float("nan") for r in rs]
        ax.plot(xs, ys, "o-", color=COLORS.get(c), label=c)
        nx = [x_of(r) for r in rs if float(r["settle_s"]) < 0]
        ax.plot(nx, [top] * len(nx), "x", color=COLORS.get(c), ms=9)
    ax.axhline(top, color="k", lw=0.5)
    ax.text(min(x_of(r) for r in rows), top * 0.97, "x: not cured within the run", fontsize=8,
            va="top")
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("cure time [s] (bit within 5 % of 7 rad/s to the end)")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    save_png(fig, path, 110)
    plt.close(fig)

if __name__ == "__main__":
    main(sys.argv[1])
