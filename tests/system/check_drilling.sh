#!/bin/sh
# check_drilling.sh TELEMETRY.csv: the last row of a drilling HIL run (config/scenarios/
# drilling.toml on the thesis bank 1204 / 1400 m) must have the bit past 1380 m and the model
# in use at 1400 m: the depth rose and the bank followed it. Exit 1 naming what is wrong.
set -eu
f=$1
awk -F, '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { depth = $col["bit_depth"]; model = $col["model_depth"] }
  END {
    if (depth + 0 < 1380) { printf "check_drilling: the bit reached %s m, not past 1380 m\n", depth; exit 1 }
    if (model + 0 != 1400) { printf "check_drilling: the model in use at the end is the %s m member, not 1400 m\n", model; exit 1 }
    printf "check_drilling: bit at %s m, model %s m\n", depth, model
  }' "$f"
