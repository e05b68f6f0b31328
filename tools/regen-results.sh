#!/usr/bin/env bash
# Regenerates every result in docs/ from today's code, step by step (each step writes to a
# scratch directory first and moves its files into docs/ only when it succeeded):
#   eval         docs/eval/{thesis,thesis-tuned,field,deviated-3000m}/, comparison.md: each preset
#                commissioned with its closed-loop stage, then eval (tools/eval/regen-docs.sh;
#                ~25 min of CPU)
#   reports      docs/reports/WELL/: the commissioning reports of those artifacts (seconds)
#   model-error  docs/eval/model-error.md on the same artifacts (tools/eval/model-error.sh; ~3 min)
#   floor        docs/eval/floor.md (tools/floor/regen-docs.sh; ~5 min)
#   phases       docs/eval/floor-phases.md (tools/floor/regen-phases.sh; ~40 min of CPU)
#   tune         docs/tune/: `stickslip tune` on thesis-1200m, the commands of docs/controllers.md
#                "Tuned baselines" and "The linear MPC" (~10 min)
#   bench        docs/eval/bench-nmpc.{txt,json}: `stickslip bench nmpc` on thesis-1200m (~2 min;
#                its figures are the machine's)
#   wells        docs/eval/wells.md: the generated-well campaign over seeds 1-50, one job a well
#                through GNU parallel (`stickslip wells`; ~8 min of CPU)
# In-process runs throughout (no vcan needed); the MPCs' solve budget 0.1 s where a step says so.
#
#   tools/regen-results.sh [--build DIR] [--only STEP,STEP...] [--jobs N]
#
# Examples:
#   cmake --build build && tools/regen-results.sh                 # everything, ~1.5 h on 2 cores
#   tools/regen-results.sh --only reports,bench && git diff --stat docs
set -euo pipefail
SRC=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
B=$SRC/build
only=eval,reports,model-error,floor,phases,tune,bench,wells
jobs=2
while [[ $# -gt 0 ]]; do
  case $1 in
    --build) B=$(cd "$2" && pwd); shift 2 ;;
    --only) only=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "regen-results: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
S=$B/tools/stickslip
[[ -x $S ]] || { echo "regen-results: $S not built (cmake --build $B)" >&2; exit 2; }
known=" eval reports model-error floor phases tune bench wells "
for s in ${only//,/ }; do
  [[ $known == *" $s "* ]] || { echo "regen-results: --only: no step '$s' (steps:$known)" >&2; exit 2; }
done
wants() { [[ ,$only, == *",$1,"* ]]; }
cd "$SRC"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
arts=$tmp/artifacts
wells=(thesis-1200m field-1200m deviated-3000m)
t_all=$(date +%s)
step() {
  echo "regen-results: $1 ($(date -u +%H:%M:%S) UTC)" >&2
}
took() {
  echo "regen-results: $1 done in $(( $(date +%s) - $2 )) s" >&2
}
cpu() { echo "$(lscpu | sed -n 's/^Model name: *//p' | head -1) (family $(lscpu | sed -n 's/^CPU family: *//p' | head -1), model $(lscpu | sed -n 's/^Model: *//p' | head -1)), $(nproc) CPUs"; }
rev=$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- . ':!docs' || echo "+changes")

# The presets' artifacts with their closed-loop stage: kept by the eval step, else made here
# (only those a step needs).
need_artifacts() {  # [WELL...] (default: the three presets)
  local t0=$(date +%s) w
  mkdir -p "$arts"
  for w in "${@:-${wells[@]}}"; do
    [[ -d $arts/$w ]] && continue
    step "commissioning $w (closed-loop stage) for the steps that need its artifact"
    "$S" commission "config/$w.toml" --out "$arts/$w" >"$tmp/com-$w.log" 2>&1 ||
      { cat "$tmp/com-$w.log" >&2; exit 1; }
  done
  took "artifacts" "$t0"
}

if wants eval; then
  t0=$(date +%s); step eval
  tools/eval/regen-docs.sh "$B" "$arts"
  took eval "$t0"
fi

if wants reports; then
  need_artifacts
  t0=$(date +%s); step reports
  for w in "${wells[@]}"; do
    d=$tmp/reports/$w
    mkdir -p "$d"
    for f in report.md commission.json hankel.csv hankel.png case1.png case2.png case3.png reduced_model.toml closed_loop.md; do
      [[ -f $arts/$w/$f ]] && cp "$arts/$w/$f" "$d/"
    done
  done
  for w in "${wells[@]}"; do rm -rf "docs/reports/$w" && mv "$tmp/reports/$w" "docs/reports/$w"; done
  took reports "$t0"
fi

if wants model-error; then
  need_artifacts
  t0=$(date +%s); step model-error
  tools/eval/model-error.sh "$B" "$arts"
  took model-error "$t0"
fi

if wants floor; then
  t0=$(date +%s); step floor
  tools/floor/regen-docs.sh "$B"
  took floor "$t0"
fi

if wants phases; then
  t0=$(date +%s); step phases
  tools/floor/regen-phases.sh "$B"
  took phases "$t0"
fi

if wants tune; then
  need_artifacts thesis-1200m
  t0=$(date +%s); step tune
  th=config/thesis-1200m.toml
  a=$arts/thesis-1200m
  # Written beside their place (docs/tune/NAME.new), so that each tuned file's `base` is the
  # relative path it keeps once moved (stickslip tune writes a relative base inside one tree).
  trap 'rm -rf "$tmp" docs/tune/*.new' EXIT
  for c in softspeed impedance; do
    "$S" tune "$c" "$th" --out "docs/tune/$c.new" >"$tmp/tune-$c.log" 2>&1 || { cat "$tmp/tune-$c.log" >&2; exit 1; }
  done
  "$S" tune linear-mpc "$th" --artifact "$a" --out docs/tune/linear-mpc.new --global-evals 150 --local-evals 50 \
    >"$tmp/tune-lmpc.log" 2>&1 || { cat "$tmp/tune-lmpc.log" >&2; exit 1; }
  "$S" tune linear-mpc "$th" --artifact "$a" --out docs/tune/linear-mpc-thesis-cost.new --keep q_torque q_wave \
    >"$tmp/tune-lmpc-cost.log" 2>&1 || { cat "$tmp/tune-lmpc-cost.log" >&2; exit 1; }
  {
    echo "# \`stickslip eval $th --artifact DIR --controllers config/controllers-tuned-thesis-1200m.toml --set main --slews 10 --solve-time 0.1\`"
    echo "# DIR: \`stickslip commission $th --out DIR\`; in-process, no loop delay; $(cpu); $(date -u +'%Y-%m-%d %H:%M UTC'), code $rev"
    "$S" eval "$th" --artifact "$a" --controllers config/controllers-tuned-thesis-1200m.toml --set main \
      --slews 10 --solve-time 0.1 --out "$tmp/tune-eval"
  } >"$tmp/comparison-thesis-1200m.txt"
  for c in softspeed impedance linear-mpc linear-mpc-thesis-cost; do
    rm -rf "docs/tune/$c.new/traces"
    rm -rf "docs/tune/$c" && mv "docs/tune/$c.new" "docs/tune/$c"
  done
  mv "$tmp/comparison-thesis-1200m.txt" docs/tune/comparison-thesis-1200m.txt
  took tune "$t0"
fi

if wants bench; then
  need_artifacts thesis-1200m
  t0=$(date +%s); step bench
  {
    echo "# \`stickslip bench nmpc config/thesis-1200m.toml --artifact DIR --json docs/eval/bench-nmpc.json\`"
    echo "# DIR: \`stickslip commission config/thesis-1200m.toml --out DIR\`; wall and thread-CPU time of each step in process; $(date -u +'%Y-%m-%d %H:%M UTC'), code $rev, load average $(cut -d' ' -f1 /proc/loadavg) at the start"
    "$S" bench nmpc config/thesis-1200m.toml --artifact "$arts/thesis-1200m" --json "$tmp/bench-nmpc.json"
  } >"$tmp/bench-nmpc.txt"
  mv "$tmp/bench-nmpc.txt" "$tmp/bench-nmpc.json" docs/eval/
  took bench "$t0"
fi

if wants wells; then
  command -v parallel >/dev/null || { echo "regen-results: wells: GNU parallel is not installed (tools/install-deps.sh)" >&2; exit 2; }
  t0=$(date +%s); step "wells (GNU parallel -j$jobs)"
  camp=out/regen-wells  # relative, as the merged page names it
  rm -rf "$camp"
  "$S" wells jobs --seeds 1-50 --out "$camp" >/dev/null
  parallel -j"$jobs" --halt never <"$camp/jobs.txt" >"$tmp/wells.log" 2>&1 || true  # a failed job is listed by merge
  for s in 5 17; do  # the floor of the two shortest wells (22 states), ~40 s each
    [[ -d $camp/$s/artifact ]] && "$S" floor "$camp/$s/well-$s.toml" --artifact "$camp/$s/artifact" \
      --json "$camp/$s/floor.json" >"$tmp/floor-$s.log" 2>&1
  done
  "$S" wells merge "$camp" >/dev/null
  wall=$(( $(date +%s) - t0 ))
  {
    echo "<!-- Generated by tools/regen-results.sh --only wells (do not edit by hand). -->"
    sed -n '1p' "$camp/wells.md"
    echo
    echo "The family of docs/wells.md \"Generated wells\", one well a seed: commissioned (the model"
    echo "only, every setting derived from the well, no \`[commission]\` table) and through eval's main"
    echo "set at the well's own targets with every controller **as shipped, derived for the well**"
    echo "(tuned baselines: \`stickslip wells jobs --closed-loop\`, ~2.5 h of CPU, a Slurm array on a"
    echo "cluster); the floor (\`stickslip floor\`) of seeds 5 and 17 only. In-process, no loop delay, MPC"
    echo "solve budget 0.1 s, slew 10 rad/s²; $(cpu); $(date -u +'%Y-%m-%d %H:%M UTC'), code $rev;"
    echo "$wall s wall with \`parallel -j$jobs\`. Commands:"
    echo
    echo '```sh'
    echo "build/tools/stickslip wells jobs --seeds 1-50 --out $camp"
    echo "parallel -j$jobs < $camp/jobs.txt"
    echo "for s in 5 17; do build/tools/stickslip floor $camp/\$s/well-\$s.toml --artifact $camp/\$s/artifact --json $camp/\$s/floor.json; done"
    echo "build/tools/stickslip wells merge $camp"
    echo '```'
    echo
    sed '1d' "$camp/wells.md"
  } >"$tmp/wells-doc.md"
  mv "$tmp/wells-doc.md" docs/eval/wells.md
  took wells "$t0"
fi

echo "regen-results: done in $(( $(date +%s) - t_all )) s ($only); see git diff --stat docs" >&2
