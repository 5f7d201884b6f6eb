#!/usr/bin/env bash
# The README's test command: every test of the workspace (unit, conformance, ABI through the built
# cdylib, the C and Fortran callers, the harness), then the Python package's tests. Installs the compilers the caller tests need.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if ! command -v gfortran >/dev/null || ! command -v gcc >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  if [ "$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq --no-install-recommends gcc gfortran
  else sudo apt-get update -qq && sudo apt-get install -y -qq --no-install-recommends gcc gfortran; fi
fi
export FUZZYMOOR_SHARED="${FUZZYMOOR_SHARED:-$PWD/../shared}"
cargo test --workspace --locked "$@"

# The Python package (python/, its own cargo workspace): build and install it into a virtual
# environment with its test dependencies, then run its tests against the programs built above.
if ! python3 -c 'import ensurepip, venv' 2>/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  if [ "$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq --no-install-recommends python3-venv python3-pip
  else sudo apt-get update -qq && sudo apt-get install -y -qq --no-install-recommends python3-venv python3-pip; fi
fi
py_venv="${FUZZYMOOR_PY_VENV:-$PWD/python/target/ci-venv}"
python3 -m venv "$py_venv"
"$py_venv/bin/python" -m pip install -q --upgrade pip
"$py_venv/bin/python" -m pip install -q ./python pytest numpy "dask[distributed]" matplotlib
# From the root, with the venv's pytest: python/ itself must not shadow the installed package.
"$py_venv/bin/pytest" -q -p no:cacheprovider python/tests
