#!/usr/bin/env bash
# tools/demo_table.py on two small summaries written here: every cell a number or "never", the
# baselines commissioning tuned (closed_loop.json's searches) beside them as shipped, an untuned
# one once, and the verdict naming a loss and a tie within a tick.
#   check_demo_table.sh SOURCE_DIR
set -euo pipefail
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/art"
echo '{"searches": [{"controller": "nmpc"}, {"controller": "impedance"}]}' >"$tmp/art/closed_loop.json"
run() { echo "{\"scenario\": \"$1\", \"controller\": \"$2\", \"ok\": true, \"error\": \"\", \"settle_s\": $3, \"eval_settle_s\": $4}"; }
head='"timing": "lockstep", "well": "w.toml", "host": "h", "artifact": "'"$tmp/art"'"'
cat >"$tmp/tuned.json" <<JSON
{$head, "runs": [$(run cure nmpc 1.10 1.10), $(run cure impedance 1.08 1.08), $(run cure stiff-pi -1 -1),
 $(run step nmpc 0.90 0.90), $(run step impedance 0.60 0.62), $(run step stiff-pi 3.0 3.0)]}
JSON
cat >"$tmp/shipped.json" <<JSON
{$head, "runs": [$(run cure impedance 2.60 2.60), $(run cure stiff-pi -1 -1), $(run step impedance 2.0 2.0),
 $(run step stiff-pi 3.0 3.0)]}
JSON
out=$(python3 "$src/tools/demo_table.py" "$tmp/tuned.json" "$tmp/shipped.json")
echo "$out"
fail() { echo "check_demo_table: FAIL: $*"; exit 1; }
grep -qE "^scenario +nmpc tuned +impedance tuned +impedance shipped +stiff-pi \(untuned\)$" <<<"$out" || fail "columns"
grep -qE "^cure +1.10 \(1.10\) +1.08 \(1.08\) +2.60 \(2.60\) +never \(never\)$" <<<"$out" || fail "cure row"
grep -q "n/a\|not run" <<<"$out" && fail "an empty cell"
grep -q "^a tuned baseline is faster than the NMPC in: step (0.90 against 0.60 s)$" <<<"$out" || fail "the loss"
grep -q "^behind by at most one 20 ms tick (a tie) in: cure (1.10 against 1.08 s)$" <<<"$out" || fail "the tie"
echo "check_demo_table: ok"
