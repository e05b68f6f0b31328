#!/usr/bin/env bash
# docs/ as a manual (issue 33): under 150 files and 6 MB, no raw benchmark output folder, and
# every PNG as tools/plot/pngsave.py writes it (a 256-colour palette: a plot saved at full size
# by a script that bypasses it, or a docs PNG left unshrunk, fails here).
#   check_docs_budget.sh SOURCE_DIR
set -euo pipefail
docs="$1/docs"
files=$(find "$docs" -type f | wc -l)
bytes=$(du -sb "$docs" | cut -f1)
fail=0
echo "docs: $files files, $bytes bytes (limits 150 files, 6291456 bytes)"
[ "$files" -lt 150 ] || { echo "FAIL: docs/ has $files files, the limit is 150" >&2; fail=1; }
[ "$bytes" -le 6291456 ] || { echo "FAIL: docs/ is $bytes bytes, the limit is 6 MB" >&2; fail=1; }
[ ! -d "$docs/eval/orders" ] || { echo "FAIL: docs/eval/orders (raw benchmark outputs) is back: tools/bench holds them" >&2; fail=1; }
while IFS= read -r -d '' png; do
  # PNG colour type (byte 25 of the file): 3 = palette.
  t=$(od -An -tu1 -j25 -N1 "$png" | tr -d ' ')
  [ "$t" = 3 ] || { echo "FAIL: $png is not a palette PNG (colour type $t): save it with tools/plot/pngsave.py" >&2; fail=1; }
done < <(find "$docs" -name '*.png' -print0)
exit $fail
