#!/usr/bin/env python3
"""The phase sweep against its floor (issue 31 point 4), from `stickslip floor --set phases
--tuned ...` JSON files: per preset and phase, the floor, the NMPC tuned for the well and the best
tuned baseline, with the goal (NMPC within 1.5x the floor, no slower than the best tuned baseline
but for one 20 ms tick where both are within 1.1x the floor).

  tools/floor/phases_table.py WELL.json...   (markdown on stdout)
"""
import json
import sys

TICK = 0.02


def fmt(s):
    return "never" if s is None or s < 0 else f"{s:.2f}"


def main():
    for path in sys.argv[1:]:
        j = json.load(open(path))
        print(f"## {j['well']}\n")
        print(f"T1 = {j['t1_s']:.3f} s; {j['timing']}; {j['machine']}; the oracle and every controller's "
              f"runs {j['cpu_seconds']:.0f} s CPU.\n")
        print("| phase (switch-on) | floor [s] | NMPC tuned [s] | NMPC / floor | best tuned baseline [s] | NMPC / best | goal (1.5x floor, no slower than the best) |")
        print("|---|---|---|---|---|---|---|")
        worst, misses = None, []
        for c in j["cases"]:
            fl = c["floor_settle_s"]
            ctl = {k["label"]: k["settle_s"] for k in c["controllers"]}
            nm = ctl.get("nmpc tuned", -1)
            base = [(s, l) for l, s in ctl.items() if l.endswith(" tuned") and l != "nmpc tuned" and s > 0]
            best = min(base) if base else (-1, "none")
            ok_floor = nm > 0 and nm <= 1.5 * fl + 1e-9
            tie = nm > 0 and best[0] > 0 and nm <= best[0] + TICK + 1e-9 and nm <= 1.1 * fl + 1e-9 and best[0] <= 1.1 * fl + 1e-9
            ok_best = nm > 0 and (best[0] < 0 or nm <= best[0] + 1e-9 or tie)
            verdict = "met" if ok_floor and ok_best else "missed: " + ", ".join(
                ([f"{nm / fl:.2f}x the floor"] if not ok_floor else []) +
                ([f"{nm - best[0]:+.2f} s on {best[1].replace(' tuned', '')}"] if not ok_best else []))
            if not (ok_floor and ok_best):
                misses.append(c["scenario"])
            if worst is None or nm < 0 or (worst[0] >= 0 and nm > worst[0]):
                worst = (nm, c["scenario"], fl)
            print(f"| {c['scenario'].replace('cure on at ', '')} | {fl:.2f} | {fmt(nm)} | "
                  f"{(nm / fl if nm > 0 else float('inf')):.2f}x | {fmt(best[0])} ({best[1].replace(' tuned', '')}) | "
                  f"{(nm / best[0] if nm > 0 and best[0] > 0 else float('inf')):.2f} | {verdict} |")
        print(f"\nWorst NMPC phase: {fmt(worst[0])} s ({worst[1]}, floor {worst[2]:.2f} s, "
              f"{worst[0] / worst[2]:.2f}x). Goal missed in {len(misses)} of {len(j['cases'])} phases"
              f"{': ' + '; '.join(m.replace('cure on at ', '') for m in misses) if misses else ''}.\n")


if __name__ == "__main__":
    main()
