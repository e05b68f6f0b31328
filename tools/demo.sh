#!/usr/bin/env bash
# `make demo`: the main job, fairly. Commissions the thesis-1200m well (model reduction, then every
# baseline tuned for the well in closed loop: the artifact's controllers.toml), then runs the
# thesis scenarios (cure, 7->10, 10->15) hardware-in-the-loop style: plant_sim and stickslipd as
# separate processes on a real vcan (user-mode Linux where the host kernel has no CAN), in
# lockstep, each run compared with the in-process eval ("vs eval" column):
#   1. the NMPC against the baselines tuned for the well (impedance, SoftSpeed, linear MPC, stiff PI);
#   2. the same baselines as shipped (config/controllers.toml derived for the well), beside them;
#   3. one real-time run of the NMPC's cure against eval replaying it;
#   4. the lockstep runs in one table (tools/demo_table.py): tuned beside shipped, eval in brackets.
# Writes the tables, traces and plots to out/ (DEMO_OUT). DEMO_OPEN_LOOP=1 adds the open-loop
# runs at 5, 7, 10 and 15 rad/s.
set -euo pipefail
build=${1:-build}
ss="$build/tools/stickslip"
out=${DEMO_OUT:-out}
start=$(date +%s)
art="$out/commission/thesis-1200m"
scen=(config/scenarios/cure.toml config/scenarios/step-7-10.toml config/scenarios/step-10-15.toml)
baselines=impedance,softspeed,linear-mpc,stiff-pi

echo "== 1/4 commissioning thesis-1200m: model reduction by balanced empirical Gramians, then each"
echo "       baseline tuned for the well in closed loop (about two minutes here)"
# its progress on stderr (a live bar on a terminal, a line per stage otherwise), then its summary
"$ss" commission config/thesis-1200m.toml --out "$art"

echo
echo "== 2/4 HIL on vcan, lockstep: the NMPC against the baselines tuned for the well ($art/controllers.toml)"
"$ss" hil "${scen[@]}" --well config/thesis-1200m.toml --artifact "$art" \
  --controller nmpc,$baselines --out "$out/hil-tuned" --json "$out/hil-tuned/summary.json"

echo
echo "== 3/4 the same baselines as shipped (config/controllers.toml derived for the well), lockstep"
"$ss" hil "${scen[@]}" --well config/thesis-1200m.toml --artifact "$art" \
  --controllers config/controllers.toml --controller $baselines \
  --out "$out/hil-shipped" --json "$out/hil-shipped/summary.json"

echo
echo "== 4/4 the NMPC's cure in real time (stickslipd at 50 Hz on its own clock; inside user-mode"
echo "       linux the three processes share one CPU), against eval replaying the run"
"$ss" hil tests/system/scenarios/cure-short.toml --well config/thesis-1200m.toml --artifact "$art" \
  --controller nmpc --realtime --compare-lockstep --out "$out/hil-realtime" \
  --json "$out/hil-realtime/summary.json" || echo "demo: the real-time run failed its comparison (a loaded host?): see $out/hil-realtime"

echo
echo "== the lockstep runs side by side: each baseline tuned for the well beside it as shipped"
/usr/bin/python3 tools/demo_table.py "$out/hil-tuned/summary.json" "$out/hil-shipped/summary.json" |
  tee "$out/demo-table.txt"

if [ "${DEMO_OPEN_LOOP:-0}" = 1 ]; then
  echo
  echo "== open loop, thesis-1200m, top drive at constant speed from rest"
  printf "%-10s %8s %10s %12s\n" "top drive" "SSI" "period s" "bit max"
  for w in 5 7 10 15; do
    "$ss" sim config/thesis-1200m.toml --top-drive-speed "$w" --duration 60 \
      --csv "$out/open_loop_$w.csv" --json "$out/open_loop_$w.json" --plot "$out/open_loop_$w.png" >/dev/null
    /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(f"{sys.argv[2]+" rad/s":<10} {j["ssi_last_20s"]:8.3f} {j["period_s"]:10.2f} {j["bit_speed_max"]:12.2f}")' \
      "$out/open_loop_$w.json" "$w"
  done
fi
echo
echo "demo: done in $(( $(date +%s) - start )) s."
echo "Where to look next:"
echo "  $out/demo-table.txt                            the table above"
echo "  $out/hil-tuned/*.png, $out/hil-shipped/*.png   bit speed, top-drive speed and torque per run"
echo "  $art/closed_loop.md             how each baseline was tuned for the well, and its figures"
echo "  $art/report.md                  the reduced model against the 86-state string"
echo "  docs/eval/comparison.md                       the same comparison on every preset well"
echo "  docs/daemon.md                                the daemon, its modes, the real-time figures"
