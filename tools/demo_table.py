#!/usr/bin/env python3
"""`make demo`'s closing table: each scenario's settle time per controller, the baselines tuned
for the well beside the same baselines as shipped, from the two lockstep HIL runs' summaries
(`stickslip hil --json`), each cell "HIL (eval)": the bus run and the in-process eval replaying it.

  demo_table.py TUNED_SUMMARY.json SHIPPED_SUMMARY.json

Example: tools/demo_table.py out/hil-tuned/summary.json out/hil-shipped/summary.json
"""
import json
import os
import sys


def settle(v):
    return "never" if v is None or v < 0 else f"{v:.2f}"


def cells(path):
    with open(path) as f:
        j = json.load(f)
    out = {}
    for r in j["runs"]:
        if not r.get("ok", False) and r.get("error"):
            out[(r["scenario"], r["controller"])] = "failed"
            continue
        hil, ev = settle(r.get("settle_s")), settle(r.get("eval_settle_s"))
        out[(r["scenario"], r["controller"])] = f"{hil} ({ev})"
    return out, j


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    tuned, tj = cells(argv[1])
    shipped, _ = cells(argv[2])
    scenarios = list(dict.fromkeys(s for s, _ in list(tuned) + list(shipped)))
    ctls = list(dict.fromkeys(c for _, c in tuned))
    # Which controllers commissioning tuned for the well (closed_loop.json's searches); the
    # others run as shipped in both summaries.
    with open(os.path.join(tj["artifact"], "closed_loop.json")) as f:
        searched = {x["controller"] for x in json.load(f)["searches"]}
    cols = []
    for c in ctls:
        if c == "nmpc":
            cols.append(("nmpc tuned" if c in searched else "nmpc", tuned, c))
        elif c not in searched:
            cols.append((f"{c} (untuned)", tuned, c))
        else:
            cols.append((f"{c} tuned", tuned, c))
            if any((s, c) in shipped for s in scenarios):
                cols.append((f"{c} shipped", shipped, c))
    print(f"settle time [s], HIL over vcan in {tj['timing']} (in-process eval in brackets); "
          f"{tj['well']}; host {tj['host']}")
    width = max(15, *(len(n) + 2 for n, _, _ in cols))
    print(f"{'scenario':<12}" + "".join(f"{n:>{width}}" for n, _, _ in cols))
    for s in scenarios:
        row = [d.get((s, c), "not run") for _, d, c in cols]
        print(f"{s:<12}" + "".join(f"{v:>{width}}" for v in row))
    lost, ties = [], []
    for s in scenarios:
        nm = tuned.get((s, "nmpc"), "")
        best = None
        for (sc, c), v in tuned.items():
            if sc != s or c == "nmpc" or c not in searched or v.startswith(("never", "failed")):
                continue
            x = float(v.split()[0])
            best = x if best is None or x < best else best
        if best is None or not nm:
            continue
        x = None if nm.startswith(("never", "failed")) else float(nm.split()[0])
        if x is None or x > best + 0.02 + 1e-9:
            lost.append(f"{s} ({nm.split()[0]} against {best:.2f} s)")
        elif x > best + 1e-9:
            ties.append(f"{s} ({x:.2f} against {best:.2f} s)")
    print("the NMPC is no slower than every tuned baseline in every scenario" if not lost
          else "a tuned baseline is faster than the NMPC in: " + "; ".join(lost))
    if ties:
        print("behind by at most one 20 ms tick (a tie) in: " + "; ".join(ties))


if __name__ == "__main__":
    main(sys.argv)
