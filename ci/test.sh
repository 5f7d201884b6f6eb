#!/usr/bin/env bash
# The README's test command: every test of the workspace (unit, conformance, ABI through the built
# cdylib, the C and Fortran callers, the harness). Installs the compilers the caller tests need.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if ! command -v gfortran >/dev/null || ! command -v gcc >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  if [ "$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq --no-install-recommends gcc gfortran
  else sudo apt-get update -qq && sudo apt-get install -y -qq --no-install-recommends gcc gfortran; fi
fi
export FUZZYMOOR_SHARED="${FUZZYMOOR_SHARED:-$PWD/../shared}"
cargo test --workspace --locked "$@"
