#!/bin/bash
# bench14.sh OUTDIR [REPEAT]: stickslip bench nmpc on the 14 artifacts (preset / strong-static, orders 2-8)
out=$1; rep=${2:-3}; S=${STICKSLIP:-build/tools/stickslip}
mkdir -p $out
for w in preset strong; do for r in 2 3 4 5 6 7 8; do a=${w}_r$r
  echo "$(date -u +%T) load $(cut -d' ' -f1 /proc/loadavg) $a" >> $out/log.txt
  $S bench nmpc ${ART:-art}/$a.toml --artifact ${ART:-art}/$a --moves 0 3 --repeat $rep --no-dynamic --json $out/${a}.json > $out/${a}.txt 2>&1
done; done
echo "$(date -u +%T) load $(cut -d' ' -f1 /proc/loadavg) end" >> $out/log.txt
