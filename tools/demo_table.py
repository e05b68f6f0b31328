#!/usr/bin/env python3
"""`make demo`'s closing table: each scenario's settle time per controller, the baselines tuned
for the well beside the same baselines as shipped, from the two lockstep HIL runs' summaries
(`stickslip hil --json`), each cell "HIL (eval)": the bus run and the in-process eval replaying it.
Which controllers are tuned: the artifact's closed_loop.json (commissioning's closed-loop stage);
without one, none is. A tie: the NMPC behind the best tuned baseline by at most one tick of the
daemon (--tick, default 0.02 s).

  demo_table.py TUNED_SUMMARY.json SHIPPED_SUMMARY.json [--tick SECONDS]

Example: tools/demo_table.py out/hil-tuned/summary.json out/hil-shipped/summary.json
"""
import json
import os
import sys


def settle(v):
    return "never" if v is None or v < 0 else f"{v:.2f}"


def runs(path):
    """{(scenario, controller): (text, settle or None)}, and the summary itself."""
    with open(path) as f:
        j = json.load(f)
    out = {}
    for r in j["runs"]:
        key = (r["scenario"], r["controller"])
        if not r.get("ok", False) and r.get("error"):
            out[key] = ("failed", None)
            continue
        s = r.get("settle_s")
        ev = f" ({settle(r['eval_settle_s'])})" if "eval_settle_s" in r else " (no eval)"
        out[key] = (settle(s) + ev, s if s is not None and s >= 0 else None)
    return out, j


def tuned_controllers(artifact):
    path = os.path.join(artifact, "closed_loop.json")
    if not os.path.isfile(path):
        return set()  # commissioned with --no-closed-loop: everything as shipped
    with open(path) as f:
        return {x["controller"] for x in json.load(f)["searches"]}


def main(argv):
    args = argv[1:]
    tick = 0.02
    if "--tick" in args:
        i = args.index("--tick")
        tick = float(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    tuned, tj = runs(args[0])
    shipped, _ = runs(args[1])
    scenarios = list(dict.fromkeys(s for s, _ in list(tuned) + list(shipped)))
    ctls = list(dict.fromkeys(c for _, c in tuned))
    searched = tuned_controllers(tj["artifact"])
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
        row = [d.get((s, c), ("not run", None))[0] for _, d, c in cols]
        print(f"{s:<12}" + "".join(f"{v:>{width}}" for v in row))
    if not searched - {"nmpc"}:
        print("no baseline was tuned for the well (its artifact has no closed-loop record)")
        return
    lost, ties, none = [], [], []
    for s in scenarios:
        best = min((v[1] for (sc, c), v in tuned.items()
                    if sc == s and c != "nmpc" and c in searched and v[1] is not None), default=None)
        nm = tuned.get((s, "nmpc"))
        if nm is None:
            continue
        x = nm[1]
        if best is None and x is None:
            none.append(s)
        elif best is None:
            continue
        elif x is None or x > best + tick + 1e-9:
            lost.append(f"{s} ({settle(x)} against {best:.2f} s)")
        elif x > best + 1e-9:
            ties.append(f"{s} ({x:.2f} against {best:.2f} s)")
    judged = [s for s in scenarios if s not in none]
    if not lost and judged:
        print("the NMPC is no slower than every tuned baseline in " +
              ("every scenario" if not none else ", ".join(judged)))
    if lost:
        print("a tuned baseline is faster than the NMPC in: " + "; ".join(lost))
    if ties:
        print(f"behind by at most one {tick * 1e3:.0f} ms tick (a tie) in: " + "; ".join(ties))
    if none:
        print("neither the NMPC nor any tuned baseline settles in: " + ", ".join(none))


if __name__ == "__main__":
    main(sys.argv)
