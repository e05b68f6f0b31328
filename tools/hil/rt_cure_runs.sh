#!/usr/bin/env bash
# The real-time NMPC cure N times with the loop-delay compensation on and N times with it off
# (stickslip hil --realtime --repeat N, one boot of tools/vcan-run each), then the settle times'
# min / p25 / median / p75 / max and the measured loop delay per set: the table of docs/journal.md
# "2026-12-20: Real-time HIL: the causal plant loop, the loop delay and the NMPC cure".
#   tools/hil/rt_cure_runs.sh [N] [SCENARIO] [OUT]     (default 10, tests/system/scenarios/cure-short.toml)
# Needs the build (build/) and the test artifact (build/tests/system/vcan/commission, see
# tests/system/CMakeLists.txt); STICKSLIP_BUILD=dir for another build tree.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
n=${1:-10}
scenario=${2:-$here/tests/system/scenarios/cure-short.toml}
out=${3:-$here/out/rt-cure}
build=${STICKSLIP_BUILD:-$here/build}
[[ $n =~ ^[0-9]+$ && $n -ge 1 ]] || { echo "rt_cure_runs.sh: N must be a positive integer, not '$n'" >&2; exit 2; }
[[ -f $scenario ]] || { echo "rt_cure_runs.sh: no scenario file '$scenario'" >&2; exit 2; }
[[ -x $build/tools/stickslip ]] || { echo "rt_cure_runs.sh: no $build/tools/stickslip (build first)" >&2; exit 2; }
artifact=$build/tests/system/vcan/commission
[[ -f $artifact/reduced_model.toml ]] ||
  { echo "rt_cure_runs.sh: no artifact; run: $build/tools/stickslip commission config/thesis-1200m.toml --out $build/tests/system/vcan/commission" >&2; exit 2; }
mkdir -p "$out"
date -u +"date: %Y-%m-%d %H:%M UTC" | tee "$out/when.txt"
echo "machine: $(lscpu | sed -n 's/^Model name:[[:space:]]*//p'), $(nproc) CPUs; load average $(cut -d' ' -f1-3 /proc/loadavg)"
for mode in on off; do
  extra=()
  [[ $mode == off ]] && extra=(--no-delay-compensation)
  # A failed run (settled never, ...) is data here, not an error: the table shows it. Each run is
  # also compared with eval given its measured loop delay, reported and not judged here.
  "$build/tools/stickslip" hil "$scenario" --controller nmpc --realtime --repeat "$n" "${extra[@]}" \
      --compare-lockstep \
      --well "$here/config/thesis-1200m.toml" --artifact "$artifact" --bin-dir "$build/bin" --no-plots --timeout 120 \
      --out "$out/$mode" --json "$out/$mode.json" > "$out/$mode.log" 2>&1 || true
  [[ -f $out/$mode.json ]] || { echo "rt_cure_runs.sh: no $out/$mode.json (see $out/$mode.log)" >&2; exit 1; }
done
python3 - "$out" <<'PY'
import json, sys, statistics
out = sys.argv[1]
def q(v, p):  # linear interpolation, as stickslip's percentile()
    v = sorted(v); k = (len(v) - 1) * p / 100; i = int(k)
    return v[i] if i + 1 >= len(v) else v[i] + (v[i + 1] - v[i]) * (k - i)
print("| compensation | runs | settled | settle s: min / p25 / median / p75 / max | eval given the measured delay: settle s min / median / max | loop delay (plant time) p50 / p99 / max ms, median of runs | status age p50 / p99 ms | solver misses (sum) |")
print("|---|---|---|---|---|---|---|---|")
for mode in ("on", "off"):
    runs = json.load(open(f"{out}/{mode}.json"))["runs"]
    s = [r["settle_s"] for r in runs if r.get("settle_s", -1) >= 0]
    ld = [r["loop_delay_ms"] for r in runs if "loop_delay_ms" in r]
    med = lambda key: statistics.median(x[key] for x in ld) if ld else float("nan")
    st = " / ".join(f"{q(s, p):.2f}" for p in (0, 25, 50, 75, 100)) if s else "-"
    e = [r["eval_settle_s"] for r in runs if r.get("eval_settle_s", -1) >= 0]
    et = " / ".join(f"{q(e, p):.2f}" for p in (0, 50, 100)) if e else "-"
    print(f"| {mode} | {len(runs)} | {len(s)} | {st} | {et} ({len(e)} settled) | {med('plant_time_p50'):.0f} / {med('plant_time_p99'):.0f} / {med('plant_time_max'):.0f} "
          f"| {med('status_age_p50'):.1f} / {med('status_age_p99'):.1f} | {sum(r['deadline_misses'] for r in runs)} |")
    fmt = lambda v: f"{v:.2f}" if v is not None and v >= 0 else "never"
    print(f"  {mode}: settle per run (real time / eval given its delay, first tick's plant time, delay mean ms):",
          "; ".join(f"{fmt(r.get('settle_s'))}/{fmt(r.get('eval_settle_s'))} t0={r.get('loop_delay_ms', {}).get('first_engaged_status_t', -1):.2f} "
                    f"d={r.get('loop_delay_ms', {}).get('plant_time_mean', -1):.1f}" for r in runs), file=sys.stderr)
PY
