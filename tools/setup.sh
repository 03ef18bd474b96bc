#!/usr/bin/env bash
# Installs the Debian 12 packages hulk-robust needs to build and test. Idempotent, non-interactive.
set -euo pipefail
packages=(
  cmake g++ make ccache pkg-config
  libcgal-dev libboost-dev libgmp-dev libmpfr-dev zlib1g-dev
  catch2 libcli11-dev nlohmann-json3-dev libtbb-dev
  python3 python3-meshio python3-numpy python3-netcdf4
  libexodusii-dev libnetcdf-dev netcdf-bin gmsh
  # examples/dealii (hulk_dealii_laplace) and tests/e2e_dealii.py
  libdeal.ii-dev
  clang-14 libclang-rt-14-dev
  libcairo2-dev python3-pil
  # hulk-robust-mpi (the mesher on p4est) and tests/e2e_mpi.py
  libp4est-dev libopenmpi-dev openmpi-bin
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
