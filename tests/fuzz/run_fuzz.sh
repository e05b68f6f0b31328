#!/usr/bin/env bash
# Builds the libFuzzer targets with clang-14 in their own build dir and fuzzes each one.
#
#   run_fuzz.sh [--ci] [--seconds N] [--jobs J] [--build DIR] [target...]
#
#   --ci        short CI run: fuzz from tests/fuzz/corpus/<t>; new inputs go to DIR/ci/ (emptied
#               on every run, nothing is kept)
#   (default)   long run: new inputs go to DIR/corpus-<t> (kept between runs, out of git);
#               tests/fuzz/corpus/<t> is read as seeds only. Merge a minimized set back by hand
#               (docs/reliability.md): seeds copied to S, then
#                 DIR/tests/fuzz/fuzz_<t> -set_cover_merge=1 S DIR/corpus-<t>
#               and the new files of S into tests/fuzz/corpus/<t>/merged/
#   --seconds   -max_total_time per target (default 20)
#   --jobs      targets fuzzed at the same time (default 2)
#   --build     build dir (default <source>/build-fuzz)
#
# Exit status: 0 all targets ran without a crash; 1 a target crashed (its reproducer is in
# DIR/crashes-<t>/, its log in DIR/logs/<t>.log); 77 clang-14 or libFuzzer is missing, or
# STICKSLIP_SKIP_FUZZ=1 (skip).
# Each run appends one line per target to DIR/fuzz-runs.tsv: date, target, seconds run, execs,
# exec/s, coverage (edges), features, corpus size, result.
set -euo pipefail

SRC=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
CI=0 SECONDS_PER=20 JOBS=2 BUILD="" TARGETS=()
while (($#)); do
  case $1 in
    --ci) CI=1 ;;
    --seconds) SECONDS_PER=$2; shift ;;
    --jobs) JOBS=$2; shift ;;
    --build) BUILD=$2; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    -*) echo "run_fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) TARGETS+=("$1") ;;
  esac
  shift
done
BUILD=${BUILD:-$SRC/build-fuzz}

if [[ ${STICKSLIP_SKIP_FUZZ:-0} == 1 ]]; then echo "run_fuzz.sh: STICKSLIP_SKIP_FUZZ=1; skipped"; exit 77; fi
CC_BIN=${FUZZ_CC:-clang-14} CXX_BIN=${FUZZ_CXX:-clang++-14}
if ! command -v "$CXX_BIN" >/dev/null || ! command -v "$CC_BIN" >/dev/null; then
  echo "run_fuzz.sh: $CXX_BIN not found (apt-get install clang-14 libclang-rt-14-dev); skipped"
  exit 77
fi
if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
    "$CXX_BIN" -x c++ -fsanitize=fuzzer -o /dev/null - 2>/dev/null; then
  echo "run_fuzz.sh: $CXX_BIN cannot link -fsanitize=fuzzer (libclang-rt-14-dev missing?); skipped"
  exit 77
fi

mkdir -p "$BUILD"
# One run at a time per build dir (make test and make test-asan may both start one).
exec 9>"$BUILD/.run_fuzz.lock"
flock 9

# Configure (only if needed) and build only the fuzz targets and what they link.
# Ninja for a new dir where installed: it compiles the control library beside the plant model
# (Make waits for each library the next links, and plant_model's linearize.cpp ran alone).
if ! grep -q '^STICKSLIP_FUZZ:BOOL=ON' "$BUILD/CMakeCache.txt" 2>/dev/null; then
  GEN=()
  [[ ! -f "$BUILD/CMakeCache.txt" ]] && command -v ninja >/dev/null && GEN=(-G Ninja)
  CC=$CC_BIN CXX=$CXX_BIN cmake -S "$SRC" -B "$BUILD" "${GEN[@]}" -DSTICKSLIP_FUZZ=ON >"$BUILD/configure.log" 2>&1 ||
    { cat "$BUILD/configure.log"; exit 1; }
fi
if ! cmake --build "$BUILD" --target fuzz_targets -j "$JOBS" >"$BUILD/build.log" 2>&1; then
  tail -50 "$BUILD/build.log"
  exit 1
fi

read -r -a ALL < <(tr ';' ' ' <"$BUILD/tests/fuzz/fuzz_names.txt")
((${#TARGETS[@]})) || TARGETS=("${ALL[@]}")

mkdir -p "$BUILD/logs"
run_one() {
  local t=$1 bin="$BUILD/tests/fuzz/fuzz_$1" seeds="$SRC/tests/fuzz/corpus/$1" corpus crashes
  if ((CI)); then
    corpus="$BUILD/ci/corpus-$t" crashes="$BUILD/ci/crashes-$t"
    rm -rf "$corpus" "$crashes"
  else
    corpus="$BUILD/corpus-$t" crashes="$BUILD/crashes-$t"
  fi
  mkdir -p "$corpus" "$crashes"
  local args=(-max_total_time="$SECONDS_PER" -timeout=10 -rss_limit_mb=2048
              -print_final_stats=1 -artifact_prefix="$crashes/")
  [[ -f "$SRC/tests/fuzz/$t.dict" ]] && args+=(-dict="$SRC/tests/fuzz/$t.dict")
  local rc=0 t0=$SECONDS
  (cd "$crashes" && UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    nice -n 10 "$bin" "${args[@]}" "$corpus" "$seeds") >"$BUILD/logs/$t.log" 2>&1 || rc=$?
  local elapsed=$((SECONDS - t0)) execs rate cov ft corp
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$BUILD/logs/$t.log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$BUILD/logs/$t.log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$BUILD/logs/$t.log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$BUILD/logs/$t.log" | tail -1 | cut -d' ' -f2)
  corp=$(ls "$corpus" | wc -l)
  local result=ok
  ((rc == 0)) || result="CRASH(rc=$rc)"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$(date -u +%FT%TZ)" "$t" "$elapsed" \
    "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$corp" "$result" >>"$BUILD/fuzz-runs.tsv"
  printf 'fuzz_%-10s %5ss  execs %-10s exec/s %-7s cov %-5s ft %-6s corpus %-5s %s\n' "$t" \
    "$elapsed" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$corp" "$result"
  if ((rc != 0)); then
    echo "---- fuzz_$t log (tail) ----"
    tail -40 "$BUILD/logs/$t.log"
    echo "---- reproducer(s) in $crashes:"; ls "$crashes"
  fi
  echo "$rc" >"$BUILD/logs/$t.rc"
}

for t in "${TARGETS[@]}"; do
  [[ -x "$BUILD/tests/fuzz/fuzz_$t" ]] || { echo "no fuzz target $t (have: ${ALL[*]})" >&2; exit 2; }
  rm -f "$BUILD/logs/$t.rc"
done
for t in "${TARGETS[@]}"; do
  run_one "$t" &
  while (($(jobs -rp | wc -l) >= JOBS)); do wait -n || true; done
done
wait
fail=0
for t in "${TARGETS[@]}"; do
  [[ "$(cat "$BUILD/logs/$t.rc" 2>/dev/null)" == 0 ]] || { fail=1; echo "fuzz_$t: FAILED"; }
done
exit "$fail"
