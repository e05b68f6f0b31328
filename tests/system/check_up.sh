#!/usr/bin/env bash
# `stickslip up` brought up and stopped as a user does: it must come up (ACTIVE on the well's law,
# the stick-slip cured within the well's goal), and on Ctrl-C (SIGINT to its process group, as
# a terminal sends it) stop with nothing left running (the user-mode-linux guest included) and
# stickslipd's telemetry complete up to the stop.
#   check_up.sh STICKSLIP WELL ARTIFACT OUT
set -uo pipefail
stickslip=$1 well=$2 artifact=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
log=$out/up.log
# Job control: the run gets its own process group, with SIGINT not ignored (a background job of a
# script without it ignores SIGINT, which a terminal's Ctrl-C never does).
set -m
"$stickslip" up "$well" --artifact "$artifact" --out "$out/run" >"$log" 2>&1 &
pid=$!
set +m
stop_run() {  # Ctrl-C first (uml-run then stops its guest), then force it
  kill -INT -- -"$pid" 2>/dev/null || return 0
  for ((j = 0; j < 200; j++)); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL -- -"$pid" 2>/dev/null
}
fail() { echo "check_up: FAIL: $*"; echo "--- $log"; cat "$log"; stop_run; exit 1; }
for ((i = 0; i < 1200; i++)); do
  grep -q "^up: UP at" "$log" && break
  grep -q "^up: NOT UP\|never up" "$log" && fail "it did not come up"
  kill -0 "$pid" 2>/dev/null || fail "it exited before coming up"
  sleep 0.1
done
grep -q "^up: UP at" "$log" || fail "not up within 120 s"
sleep 2
kill -INT -- -"$pid"
for ((i = 0; i < 300; i++)); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$pid" 2>/dev/null && fail "still running 30 s after Ctrl-C"
wait "$pid"
rc=$?
grep -q "^up: stopped (Ctrl-C)" "$log" || fail "no clean stop after Ctrl-C (exit $rc)"
[ "$rc" = 0 ] || fail "exit status $rc after a run that came up"
pgrep -g "$pid" >/dev/null && fail "processes of its group left: $(pgrep -g "$pid" -a)"
pgrep -f "umid=vcan-run" >/dev/null && fail "a user-mode-linux guest left: $(pgrep -f -a umid=vcan-run)"
tele=$out/run/telemetry.csv
[ -s "$tele" ] || fail "no telemetry"
[ "$(tail -c1 "$tele" | od -An -c | tr -d ' ')" = '\n' ] || fail "telemetry's last line cut off"
up_t=$(sed -n 's/^up: UP at \([0-9.]*\) s.*/\1/p' "$log")
last_t=$(tail -n1 "$tele" | cut -d, -f1)
awk -v a="$last_t" -v b="$up_t" 'BEGIN { exit !(a + 0 >= b + 1.5) }' ||
  fail "telemetry ends at $last_t s, the run was up at $up_t s and stopped 2 s later: not flushed"
echo "check_up: up at $up_t s, stopped on Ctrl-C, telemetry to $last_t s, nothing left running"
cat "$log" | grep "^up: \(UP\|stopped\)"
