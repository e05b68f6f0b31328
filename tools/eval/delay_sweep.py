#!/usr/bin/env python3
"""Every controller through the cure and both steps (10 rad/s^2) against the rig's loop delay,
in process (`stickslip eval --delay`), with the MPCs' delay compensation on and off. Writes
OUT/runs/<ms>_<comp|nocomp>.json (one eval each; kept and reused with --reuse),
OUT/delay-table.md and OUT/delay-sweep.png.

Example (from the repository root, after `stickslip commission config/thesis-1200m.toml
--out out/commission/thesis-1200m`):
  /usr/bin/python3 tools/eval/delay_sweep.py --artifact out/commission/thesis-1200m --out docs/eval/delay
"""
import argparse
import json
import os
import platform
import subprocess
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plot"))
from pngsave import save_png  # noqa: E402

DELAYS = [0, 10, 20, 40, 60]
SCENARIOS = ["cure", "step 7-10", "step 10-15"]
CONTROLLERS = ["stiff-pi", "softspeed", "impedance", "linear-mpc", "nmpc"]
COLORS = {"stiff-pi": "tab:gray", "softspeed": "tab:orange", "impedance": "tab:green",
          "linear-mpc": "tab:purple", "nmpc": "tab:blue"}


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip() + f" ({os.cpu_count()} vCPUs)"
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def run_eval(a, ms, comp, path):
    cmd = [a.stickslip, "eval", a.config, "--artifact", a.artifact, "--slews", "10",
           "--delay", str(ms), "--no-plots", "--json", path]
    if not comp:
        cmd.append("--no-delay-compensation")
    print("delay_sweep:", " ".join(cmd), file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def settle_of(path):
    with open(path) as f:
        j = json.load(f)
    return {(r["controller"], r["scenario"]): r["settle_s"] for r in j["runs"]}


def fmt(x):
    return "never" if x is None or x < 0 else f"{x:.2f}"


def table(res, a):
    lines = [f"Settle time [s] against the total loop delay (half sensor, half actuation), slew "
             f"10 rad/s^2. Timing: in-process (`stickslip eval --delay`), so the delay is exactly "
             f"the rig's; machine: {cpu_name()}; model: `{a.artifact}` (commissioned from "
             f"`{a.config}`). `never`: not within the run. Only the MPCs compensate; the other "
             f"controllers are the same in both halves.", ""]
    head = " | ".join(f"{d} ms" for d in DELAYS)
    nhead = " | ".join(f"{d} ms" for d in DELAYS[1:])
    for sc in SCENARIOS:
        lines += [f"**{sc}**", "", f"| controller | {head} | uncompensated: {nhead} |",
                  "|---" * (1 + 2 * len(DELAYS) - 1) + "|"]
        for c in CONTROLLERS:
            comp = [fmt(res[(d, True)].get((c, sc))) for d in DELAYS]
            nocomp = [fmt(res[(d, False)].get((c, sc))) for d in DELAYS[1:]]
            lines.append(f"| {c} | " + " | ".join(comp) + " | " + " | ".join(nocomp) + " |")
        lines.append("")
    return "\n".join(lines)


def plot(res, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(SCENARIOS), figsize=(14, 4.2), sharey=False)
    for ax, sc in zip(axes, SCENARIOS):
        for c in CONTROLLERS:
            for comp, style in ((True, "-o"), (False, "--x")):
                if not comp and "mpc" not in c:
                    continue
                ys = [res[(d, comp)].get((c, sc)) for d in DELAYS]
                ys = [y if y is not None and y >= 0 else float("nan") for y in ys]
                label = c + ("" if comp or "mpc" not in c else " (no compensation)")
                ax.plot(DELAYS, ys, style, color=COLORS[c], label=label)
        ax.set_title(sc)
        ax.set_xlabel("loop delay [ms]")
        ax.set_ylabel("settle time [s] (missing: never)")
        ax.axhline(1.5 if sc == "cure" else 2.0, color="k", lw=0.8, ls=":")
        ax.set_yscale("log")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.suptitle("in-process eval with the rig's loop delay; dotted: the goal")
    fig.tight_layout()
    save_png(fig, os.path.join(out, "delay-sweep.png"), 110)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--stickslip", default="build/tools/stickslip")
    p.add_argument("--config", default="config/thesis-1200m.toml")
    p.add_argument("--artifact", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--reuse", action="store_true", help="keep runs already in OUT/runs")
    a = p.parse_args()
    if not os.path.exists(a.artifact):
        sys.exit(f"delay_sweep: --artifact {a.artifact}: no such file or directory")
    os.makedirs(os.path.join(a.out, "runs"), exist_ok=True)
    res = {}
    for d in DELAYS:
        for comp in (True, False):
            path = os.path.join(a.out, "runs", f"{d}_{'comp' if comp else 'nocomp'}.json")
            if d == 0 and not comp:
                res[(d, comp)] = res[(d, True)]
                continue
            if not (a.reuse and os.path.exists(path)):
                run_eval(a, d, comp, path)
            res[(d, comp)] = settle_of(path)
    with open(os.path.join(a.out, "delay-table.md"), "w") as f:
        f.write(table(res, a) + "\n")
    plot(res, a.out)
    print(table(res, a))


if __name__ == "__main__":
    main()
