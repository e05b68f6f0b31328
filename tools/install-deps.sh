#!/usr/bin/env bash
# Installs the Debian 12 packages stickslip needs, only those missing.
# Why each is here: docs/dependencies.md.
set -euo pipefail
pkgs=(cmake g++ make pkg-config
      libeigen3-dev libsundials-dev libnlopt-cxx-dev catch2
      libtomlplusplus-dev libcli11-dev libsystemd-dev nlohmann-json3-dev parallel
      can-utils kmod user-mode-linux iproute2 systemd
      python3 python3-matplotlib python3-numpy pngquant
      clang-14 libclang-rt-14-dev)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages and not root; run: sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# --no-install-recommends: libsundials-dev would otherwise pull MPI, PETSc docs and more.
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
