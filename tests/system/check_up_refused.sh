#!/usr/bin/env bash
# `stickslip up` on a well commissioning refuses (thesis-1200m with a drive whose top speed, 7
# rad/s, is below any stable steady rotation: no operating point to reduce the model at). It must
# say so, run what stickslipd ships for a well without a model (stickslipd --no-model: the guard's
# baseline law, impedance unless configured), ACTIVE on it after the switch-on, and stop at the
# end of --duration with nothing left running.
#   check_up_refused.sh STICKSLIP SOURCE_DIR OUT
set -uo pipefail
stickslip=$1 src=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
well=$out/refused-well.toml
sed -e 's/^torque_limit = 60000.0.*/&\nspeed_max = 7.0/' -e 's/^range = \[5.0, 15.0\]/range = [4.0, 6.0]/' \
  -e '0,/^name = .*/s//name = "refused-well"/' "$src/config/thesis-1200m.toml" >"$well"
grep -q '^speed_max = 7.0' "$well" || { echo "check_up_refused: the well's edit did not apply"; exit 1; }
log=$out/up.log
(cd "$out" && "$stickslip" up "$well" --duration 12 --out "$out/run") >"$log" 2>&1
rc=$?
fail() { echo "check_up_refused: FAIL: $*"; echo "--- $log"; cat "$log"; exit 1; }
grep -q "top_drive.speed_max: steady rotation is not stable" "$log" || fail "commissioning's refusal not shown"
grep -q "^up: commissioning refused the well" "$log" || fail "up did not say that commissioning refused the well"
grep -q "^up: well .*, no model" "$log" || fail "up did not say it runs without a model"
grep -q "^up: law impedance (--no-model" "$log" || fail "not the law stickslipd ships without a model (impedance)"
grep -q "stickslipd: well .*no model (--no-model)" "$out/run/stickslipd.log" || fail "stickslipd not started with --no-model"
grep -qE "^up: t +[0-9.]+ s  ACTIVE +impedance" "$log" || fail "stickslipd never ACTIVE on the impedance law"
grep -q "^up: stopped (the run's duration); stickslipd exit 0" "$log" || fail "no clean stop at the run's end (exit $rc)"
grep -qE "^up: (UP|NOT UP) at" "$log" || fail "no verdict on the cure against the well's goal"
[ -e "$out/out/commission/refused-well" ] && fail "commissioning left an artifact for a refused well"
pgrep -f "umid=vcan-run" >/dev/null && fail "a user-mode-linux guest left: $(pgrep -f -a umid=vcan-run)"
echo "check_up_refused: refused, ran impedance without a model, stopped cleanly (exit $rc)"
grep "^up: \(UP\|NOT UP\|law\|stopped\)" "$log"
exit 0
