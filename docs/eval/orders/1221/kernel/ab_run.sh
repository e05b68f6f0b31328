#!/bin/bash
# A/B: base (main af32985) vs new, interleaved per artifact. $1: tag
T=${1:-ab}; D=/tmp/h1art/ab
NEW=/tmp/h1art/stickslip-new; BASE=/tmp/h1art/stickslip-base
for w in preset strong; do for N in 2 3 4 5 6 7 8; do
  C=/work/h1/config/thesis-1200m.toml; [ $w = strong ] && C=/work/h1/tests/control/data/thesis-1200m-strong-static.toml
  for v in base new; do
    B=$BASE; [ $v = new ] && B=$NEW
    echo "$v ${w} r$N $(date -u +%H:%M:%S) $(cut -d' ' -f1-3 /proc/loadavg)" >> $D/${T}_log.txt
    $B bench nmpc $C --artifact /tmp/h1art/${w}_r$N --moves 0 3 --repeat 3 --no-dynamic --json $D/${T}-${v}_${w}_r$N.json > $D/${T}-${v}_${w}_r$N.txt 2>&1
  done
done; done
echo "end $(date -u +%H:%M:%S) $(cut -d' ' -f1-3 /proc/loadavg)" >> $D/${T}_log.txt
