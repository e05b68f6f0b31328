#!/bin/sh
# `stickslip commission` on bad input: exit status 2, a message naming the problem, and no output
# directory (no artifact); a well it refuses for a physical cause (no stable steady state below
# the drive's top speed) exits 3 (STATUS=3 below). Usage: cli_bad_input.sh STICKSLIP CONFIG_DIR
set -u
bin=$1
cfgdir=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
check() {  # name config-text expected-message [extra options]; STATUS: the exit status (2)
  printf '%s\n' "$2" > "$tmp/$1.toml"
  "$bin" commission "$tmp/$1.toml" --out "$tmp/out-$1" -q ${4:-} > "$tmp/$1.log" 2>&1
  rc=$?
  want=${STATUS:-2}
  [ $rc -eq "$want" ] || fail "$1: exit status $rc, expected $want: $(cat "$tmp/$1.log")"
  grep -q "$3" "$tmp/$1.log" || fail "$1: message lacks '$3': $(cat "$tmp/$1.log")"
  [ ! -e "$tmp/out-$1" ] || fail "$1: output directory left behind"
  ls -a "$tmp" | grep -q "out-$1.staging" && fail "$1: staging directory left behind"
  echo "ok: $1: $(tail -1 "$tmp/$1.log")"
}
base=$(cat "$cfgdir/thesis-1200m.toml")
check unstable "$base
[commission]
omega = 5" "not a stable operating point"
check badkey "$base
[commission]
sizez = [1]" "commission.sizez"
STATUS=3
check no-stable-speed "$(printf '%s\n' "$base" | sed -e 's/^torque_limit = 60000.0.*/&\nspeed_max = 7.0/' \
  -e 's/^range = \[5.0, 15.0\]/range = [4.0, 6.0]/')" "top_drive.speed_max: steady rotation is not stable at the drive's top speed"
STATUS=2
check badplant "$(printf '%s\n' "$base" | sed 's/^stiffness = 35950.0/stiffness = -1/')" "stiffness"
# --depths: refused before any commissioning (no output directory either)
check depths-syntax "$base" "expected FROM:TO:STEP" "--depths 1000:3000"
check depths-order "$base" "TO is below FROM" "--depths 3000:1000:250"
check depths-count "$base" "at most 40" "--depths 100:100000:10"
check depths-short "$base" "needs at least one element" "--depths 10"
check depths-same "$base" "give the same string" "--depths 1000,1010"
check depths-json "$base" "not with --depths" "--depths 1400 --json $tmp/x.json"
exit 0
