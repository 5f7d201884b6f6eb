#!/usr/bin/env bash
# Per-call cost of USER_FORCE through the C ABI, measured by an independent C host
# (tests/c/bench_user_force.c) that dlopen's the release library: the shipped
# fis/lng_berth.json (two units, the 5x5 FIS), a sway + roll motion, STAGE 1 and 2 alternating.
#
# Usage: bash ci/bench_abi.sh [CALLS] [RUNS]     (defaults 200000 calls, 3 runs)
# Prints each run and the median per mode ("default" = the shipped config's logging, "off" =
# no per-step CSV). Builds the release library first unless SKIP_BUILD=1; LIB=PATH times another
# build of the library (e.g. a baseline) instead of target/release/libuser_force64.so.
set -euo pipefail
cd "$(dirname "$0")/.."
calls=${1:-200000}
runs=${2:-3}
if [ "${SKIP_BUILD:-0}" != 1 ] && [ -z "${LIB:-}" ]; then
  cargo build --release --locked --lib
fi
lib=${LIB:-"$PWD/target/release/libuser_force64.so"}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
gcc -O2 -Wall -Wextra -Werror -std=c11 -D_DEFAULT_SOURCE -o "$work/bench_user_force" \
  tests/c/bench_user_force.c -ldl -lm
export FUZZYMOOR_CONFIG="$PWD/fis/lng_berth.json"
for mode in default off; do
  figures=()
  for _ in $(seq "$runs"); do
    rm -rf "$work/logs" && mkdir "$work/logs"
    line=$(FUZZYMOOR_LOG_DIR="$work/logs" "$work/bench_user_force" "$lib" "$calls" "$mode")
    echo "$line"
    figures+=("$(sed -E 's/.*wall_ns_per_call=([0-9.]+).*/\1/' <<<"$line")")
  done
  median=$(printf '%s\n' "${figures[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  echo "median csv=$mode: ${median} ns/call (wall, $runs runs of $calls calls)"
done
