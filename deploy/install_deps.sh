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
  mkdocs  # the documentation site: mkdocs build --strict (tests/docs/check_docs.sh)
  # The Python client (client/python/, package hevsize) and its tests, on Debian's
  # /usr/bin/python3: gRPC and protobuf 3.21 (the generated stubs' runtime),
  # pandas (Evaluations.to_pandas) and matplotlib (the plot_* helpers).
  python3 python3-grpcio python3-protobuf python3-pandas python3-matplotlib
  # pip install client/python into a venv, offline (docs/tutorial/from-python.md).
  python3-venv python3-pip python3-setuptools python3-wheel
  # The Octave/MATLAB toolbox's tests (client/matlab/): octave-cli 7, gnuplot
  # for its figures.
  octave gnuplot-nox
  # The dashboard (hevsize-server --http-listen): cpp-httplib 0.11 (header and
  # shared library).
  libcpp-httplib-dev
)
# The dashboard's browser test (tests/server/http/dashboard_browser_test.py):
# headless Chromium driven by Selenium; HEVSIZE_SKIP_BROWSER_DEPS=1 leaves
# them out (the container build, which runs no test).
if [ "${HEVSIZE_SKIP_BROWSER_DEPS:-0}" != 1 ]; then
  PACKAGES+=(chromium chromium-driver python3-selenium)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# The schema checker of the Kubernetes manifests (CTest deploy_validate_manifests,
# deploy/validate_manifests.mjs): npm's kubernetes-models and yaml, into
# $HEVSIZE_K8S_VALIDATE_PREFIX (default /tmp/k8s-validate), when npm exists and
# they are absent. Not fatal: without them that test is skipped.
K8S_PREFIX="${HEVSIZE_K8S_VALIDATE_PREFIX:-/tmp/k8s-validate}"
if command -v npm >/dev/null 2>&1 && [ ! -d "$K8S_PREFIX/node_modules/kubernetes-models" ]; then
  echo "deploy/install_deps.sh: installing kubernetes-models and yaml (npm) into $K8S_PREFIX"
  mkdir -p "$K8S_PREFIX"
  (cd "$K8S_PREFIX" && npm install --no-save --no-package-lock --no-audit --no-fund --loglevel=error \
      kubernetes-models@5.1.0 yaml@2.9.1 >/dev/null) ||
    echo "deploy/install_deps.sh: npm install failed; the manifest schema test will be skipped" >&2
fi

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
