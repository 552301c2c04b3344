#!/usr/bin/env bash
# Installs the Debian 12 packages hevsize needs, and only those that are absent.
# Runs apt-get update once, and only when something must be installed.
set -euo pipefail

PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev libnlopt-cxx-dev
  libsqlite3-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler libssl-dev libabsl-dev
  libcli11-dev
  prometheus-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang ccache
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "deploy/install_deps.sh: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "deploy/install_deps.sh: missing packages ${missing[*]} and not root (no sudo)" >&2
    exit 1
  fi
fi
echo "deploy/install_deps.sh: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
