#!/usr/bin/env bash
# Self-test of tools/vcan-run: vcan0 is up, cwd and environment carry over, the exit status
# propagates, a missing user-mode-linux and a timeout give clear errors, a command marked as
# unable to run under UML is skipped (77) with the reason.
set -uo pipefail
run=${1:?usage: vcan_run_selftest.sh path/to/vcan-run}
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$(mktemp -d)" || exit 1
here=$PWD

export VCAN_SELFTEST_VAR="a b'c"
out=$("$run" bash -c 'ip link show vcan0 | grep -q "state UNKNOWN\|UP" || exit 90
  [ "$PWD" = "'"$here"'" ] || exit 91
  [ "$VCAN_SELFTEST_VAR" = "a b'"'"'c" ] || exit 92
  echo "inside ok"; exit 7' 2>&1)
rc=$?
[ $rc = 7 ] || fail "exit status $rc (want 7); output: $out"
grep -q "inside ok" <<<"$out" || fail "command output missing: $out"

out=$(VCAN_RUN_MODE=uml VCAN_RUN_UML=/nonexistent/linux "$run" true 2>&1)
rc=$?
[ $rc = 125 ] && grep -q "user-mode-linux" <<<"$out" || fail "missing UML: rc $rc, '$out'"

out=$(VCAN_RUN_MODE=uml VCAN_RUN_UML_UNSUPPORTED="needs ASan" "$run" true 2>&1)
rc=$?
[ $rc = 77 ] && grep -q "skipped.*needs ASan" <<<"$out" || fail "UML unsupported: rc $rc, '$out'"

start=$(date +%s)
out=$(VCAN_RUN_MODE=uml "$run" --timeout 2 sleep 60 2>&1)
rc=$?
[ $rc = 124 ] && grep -q "timed out" <<<"$out" || fail "timeout: rc $rc, '$out'"
[ $(( $(date +%s) - start )) -lt 15 ] || fail "timeout took too long"
rm -rf "$here"
echo "vcan-run self-test passed"
