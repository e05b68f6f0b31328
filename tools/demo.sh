#!/usr/bin/env bash
# `make demo`: the main job. Open-loop runs of the thesis scenario on the 86-state plant
# (top drive at 5, 7, 10 and 15 rad/s from rest), a table of stick-slip figures, and plots.
set -euo pipefail
build=${1:-build}
out=${DEMO_OUT:-out/demo}
ss="$build/tools/stickslip"
mkdir -p "$out"
cfg=config/thesis-1200m.toml
printf "%-10s %8s %10s %12s\n" "top drive" "SSI" "period s" "bit max"
csvs=(); labels=()
for w in 5 7 10 15; do
  "$ss" sim "$cfg" --top-drive-speed "$w" --duration 60 --csv "$out/open_loop_$w.csv" \
        --json "$out/open_loop_$w.json" >/dev/null
  /usr/bin/python3 - "$out/open_loop_$w.json" "$w" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]+' rad/s':<10} {j['ssi_last_20s']:8.3f} {j['period_s']:10.2f} {j['bit_speed_max']:12.2f}")
PY
  csvs+=("$out/open_loop_$w.csv"); labels+=(--label "$w rad/s")
done
IFS=, ; joined="${csvs[*]}"; unset IFS
/usr/bin/python3 tools/plot/plot_timeseries.py "$joined" "$out/open_loop_bit_speed.png" \
  --title "thesis-1200m, open loop: bit speed at constant top-drive speeds" \
  --panel "bit_speed:rad/s" "${labels[@]}" || echo "demo: plotting failed (is python3-matplotlib installed?)" >&2
echo "SSI over the last 20 s of 60 s: >= 0.9 stick-slip, <= 0.05 steady"
echo "wrote $out/open_loop_*.csv, *.json and $out/open_loop_bit_speed.png"
