#!/usr/bin/env bash
# The tree's layers (docs/architecture.md): a folder includes only headers of the folders below
# it, and stickslipd links neither the rig (plant_sim/app) nor CVODE.
#   check_layers.sh SOURCE_DIR STICKSLIPD
set -euo pipefail
src=$1 daemon_bin=$2
fail=0

# headers each folder may include (stickslip/<prefix>/...), besides its own
declare -A allowed=(
  [common]="common"
  [rt]="runtime"
  [proto]="proto runtime common"
  [plant_sim/include]="plant common"
  [plant_sim/src]="plant common"
  [plant_sim/app]="rig plant proto runtime common"
  [daemon/model]="model plant common"
  [daemon/control]="control model plant runtime common"
  [daemon/app]="daemon control model plant proto runtime common"
)
for dir in "${!allowed[@]}"; do
  pattern=$(printf '%s|' ${allowed[$dir]}); pattern=${pattern%|}
  bad=$(grep -rnE '#include "stickslip/[a-z_]+/' "$src/$dir" --include='*.cpp' --include='*.hpp' \
          --include='*.inl' | grep -vE "#include \"stickslip/($pattern)/" || true)
  if [ -n "$bad" ]; then
    echo "layers: $dir includes a header of a folder above it or beside it (allowed: ${allowed[$dir]}):"
    echo "$bad" | sed "s|$src/||; s/^/  /"
    fail=1
  fi
done

# daemon/ and plant_sim/ side by side: daemon/ takes the plant's model library only (its headers
# in plant_sim/include, never the simulator's or the rig's delay lines), plant_sim/ nothing of daemon/.
bad=$(grep -rnE '#include "stickslip/plant/(simulator|delay_line)\.hpp"' "$src/daemon" --include='*.cpp' \
        --include='*.hpp' || true)
if [ -n "$bad" ]; then
  echo "layers: daemon/ includes the plant's simulator side (only its model library is allowed):"
  echo "$bad" | sed "s|$src/||; s/^/  /"
  fail=1
fi
bad=$(grep -rnE '#include "stickslip/(daemon|control|model)/' "$src/plant_sim" --include='*.cpp' \
        --include='*.hpp' --include='*.inl' || true)
if [ -n "$bad" ]; then
  echo "layers: plant_sim/ includes a header of daemon/:"
  echo "$bad" | sed "s|$src/||; s/^/  /"
  fail=1
fi

# The tick's three parts (daemon/app: bus_io, supervision, controller_manager) side by side:
# none includes another; core.hpp passes between them.
parts=(bus_io supervision controller_manager)
for p in "${parts[@]}"; do
  others=$(printf '%s|' "${parts[@]}" | sed "s/\b$p|//; s/|$//")
  for f in "$src/daemon/app/include/stickslip/daemon/$p.hpp" "$src/daemon/app/src/$p.cpp"; do
    bad=$(grep -nE "#include \"stickslip/daemon/($others|core)\.hpp\"" "$f" || true)
    if [ -n "$bad" ]; then
      echo "layers: ${f#$src/} includes another part of the tick:"
      echo "$bad" | sed 's/^/  /'
      fail=1
    fi
  done
done

libs=$(ldd "$daemon_bin")
if grep -qi 'sundials' <<<"$libs"; then
  echo "layers: $daemon_bin links CVODE (SUNDIALS):"; grep -i sundials <<<"$libs" | sed 's/^/  /'
  fail=1
fi
if nm -C "$daemon_bin" | grep -qE ' (T|W) stickslip::rig::'; then
  echo "layers: $daemon_bin contains code of the rig library (plant_sim/app)"
  fail=1
fi
[ $fail -eq 0 ] && echo "layers: every include goes down; the tick's parts stand side by side; stickslipd links neither CVODE nor the rig"
exit $fail
