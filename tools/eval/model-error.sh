#!/usr/bin/env bash
# The model-error table (docs/eval/model-error.md): each preset's controllers, commissioned and
# tuned for the well (`stickslip commission`, its closed-loop stage), run through eval's
# model-error set: the cure on a plant that differs from the commissioned one (string length
# +-10/20 %, pipe stiffness +-10 %, wall and bit friction +-30 %, bit law p 1.5 and 3, WOB
# +-30 %, torque sensor +-5 % bias and +-3 % scale, a drive with half its gains and 50 % more
# inertia), each switched on as the main set's cure and at the NMPC's worst phase of the phase
# sweep. In-process, no loop delay, MPC solve budget 0.1 s (lockstep figures).
#
#   tools/eval/model-error.sh [BUILD_DIR] [ARTIFACTS]
#
# ARTIFACTS: a directory holding WELL/ artifacts of `stickslip commission config/WELL.toml
# --out ARTIFACTS/WELL` (with its closed-loop stage) to reuse; without it each preset is
# commissioned anew (~2-4 min wall each on 2 cores). The eval runs take ~3 min of CPU.
#
# Example: tools/eval/model-error.sh build && git diff docs/eval/model-error.md
set -euo pipefail
SRC=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
B=$(cd "${1:-$SRC/build}" && pwd)
S="$B/tools/stickslip"
[[ -x $S ]] || { echo "model-error.sh: $S not built (cmake --build $B)" >&2; exit 2; }
cd "$SRC"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
art=${2:-$tmp/art}
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
when=$(date -u +"%Y-%m-%d %H:%M UTC")
rev=$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- . ':!docs' || echo "+changes")
wells=(thesis-1200m field-1200m deviated-3000m)

for w in "${wells[@]}"; do
  if [[ ! -f $art/$w/controllers.toml ]]; then
    echo "model-error: commission $w" >&2
    "$S" commission "config/$w.toml" --out "$art/$w" >"$tmp/com-$w.log" 2>&1 ||
      { cat "$tmp/com-$w.log" >&2; exit 1; }
  fi
  # The NMPC's worst switch-on time of the phase sweep on the nominal plant (never is worst).
  "$S" eval "config/$w.toml" --artifact "$art/$w" --controllers "$art/$w/controllers.toml" \
    --only nmpc --set phases --solve-time 0.1 --no-plots --out "$tmp/ph-$w" >/dev/null
  worst=$(awk -F, 'NR > 1 && $1 == "phases" { v = $5 < 0 ? 1e9 : $5; if (v > w) { w = v; n = $2 } }
                   END { sub(/^cure on at /, "", n); sub(/ s$/, "", n); print n }' "$tmp/ph-$w/summary.csv")
  echo "model-error: eval $w (worst phase: on at $worst s)" >&2
  "$S" eval "config/$w.toml" --artifact "$art/$w" --controllers "$art/$w/controllers.toml" \
    --only softspeed impedance linear-mpc nmpc --set main phases model-error --slews 10 \
    --error-phase "$worst" --solve-time 0.1 --no-plots --out "$tmp/ev-$w" >"$tmp/ev-$w.txt"
  echo "$worst" >"$tmp/worst-$w"
done

# summary.csv: set,scenario,slew,controller,settle_s,... (settle_s < 0: never)
table() {  # WELL -> markdown rows
  awk -F, '
    function fmt(x) { return x < 0 ? "never" : sprintf("%.2f", x) }
    NR > 1 && $1 == "main" && $2 == "cure" { nom[$4] = $5; if ($4 == "nmpc") nominal = $5 }
    NR > 1 && $1 == "phases" && $2 == "cure on at " worst " s" { pnom[$4] = $5 }
    NR > 1 && $1 == "model-error" { s[$2, $4] = $5; if (!($2 in seen)) { seen[$2] = 1; order[++n] = $2 } }
    END {
      printf "NMPC nominal cure (main set, the commissioned plant): %s s; switched on at the phase sweep'"'"'s worst for the NMPC (%s s): %s s. Goal in each case: within 1.5 times the nominal cure of the same switch-on (%s and %s s) and no slower than the best tuned baseline.\n\n", fmt(nominal), worst, fmt(pnom["nmpc"]), fmt(1.5 * nominal), fmt(1.5 * pnom["nmpc"])
      print "| case | NMPC | NMPC / nominal | softspeed | impedance | linear-mpc | best tuned baseline | goal |"
      print "|---|---|---|---|---|---|---|---|"
      met = 0
      for (i = 1; i <= n; i++) {
        c = order[i]; nm = s[c, "nmpc"]; best = -1; who = "-"
        ph = c ~ / [(]phase[)]$/
        ref = ph ? pnom["nmpc"] : nominal
        split("softspeed impedance linear-mpc", b, " ")
        for (k = 1; k <= 3; k++) { v = s[c, b[k]]; if (v >= 0 && (best < 0 || v < best)) { best = v; who = b[k] } }
        ok = nm >= 0 && ref > 0 && nm <= 1.5 * ref + 1e-9 && (best < 0 || nm <= best + 1e-9)
        met += ok
        ratio = (nm >= 0 && ref > 0) ? sprintf("%.2f", nm / ref) : "-"
        same = 1
        split("nmpc softspeed impedance linear-mpc", a4, " ")
        for (k = 1; k <= 4; k++) if (s[c, a4[k]] != (ph ? pnom[a4[k]] : nom[a4[k]])) same = 0
        label = c
        if (same) { label = c " (every controller as on the nominal plant)"; nsame++ }
        printf "| %s | %s | %s | %s | %s | %s | %s | %s |\n", label, fmt(nm), ratio, fmt(s[c, "softspeed"]),
               fmt(s[c, "impedance"]), fmt(s[c, "linear-mpc"]), best < 0 ? "none cures" : who " " fmt(best),
               ok ? "met" : "**missed**"
      }
      printf "\nGoal met in %d of %d cases (in %d every controller settled as on the nominal plant: the well lacks what the case changes, or no law sees it).\n", met, n, nsame + 0
    }' worst="$(cat "$tmp/worst-$1")" "$tmp/ev-$1/summary.csv"
}

{
  echo "# The model-error set: the cure on a plant unlike the commissioned one"
  echo
  echo "Generated by \`tools/eval/model-error.sh\` (do not edit by hand). Each preset commissioned with"
  echo "its closed-loop stage (every controller tuned for the well on the commissioned plant, its"
  echo "artifact's controllers.toml), then \`stickslip eval config/WELL.toml --artifact DIR --controllers"
  echo "DIR/controllers.toml --set main phases model-error --error-phase T --slews 10 --solve-time 0.1\`,"
  echo "T the NMPC's worst switch-on time of the phase sweep on the nominal plant (a case \"(phase)\" is"
  echo "switched on then; its goal is against the nominal run at T): the controllers keep"
  echo "the commissioned model and settings, the plant changes (plant/model_error.hpp \`ModelError\`,"
  echo "which \`stickslip hil --model-error\` runs on the bus too; a longer string is every element"
  echo "longer, the BHA with the pipe). Settle = time from switch-on"
  echo "until the bit speed stays within 5 % of the target; \"slow drive\": the PI drive's gains halved"
  echo "and its inertia +50 %. In-process, no loop delay, lockstep; $cpu,"
  echo "$(nproc) CPUs; $when, code $rev."
  for w in "${wells[@]}"; do
    echo
    echo "## $w"
    echo
    table "$w"
  done
} >"$tmp/model-error.md"
mv "$tmp/model-error.md" docs/eval/model-error.md
echo "model-error: wrote docs/eval/model-error.md" >&2
