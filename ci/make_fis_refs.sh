#!/usr/bin/env bash
# Regenerate the reference outputs of the shipped controllers (fis/*.fis -> fis/*.ref.csv).
#
# usage: ci/make_fis_refs.sh [--regen-inputs] [MODEL.fis ...]
#   default models : every fis/*.fis
#   --regen-inputs : also rewrite fis/NAME.in.csv (deterministic: grid + term vertices +
#                    seeded random points + out-of-range rows; same bytes on every run)
#
# Reference engine: ../shared/oracle/octave_eval.sh (Octave + fuzzy-logic-toolkit 0.4.6 under the
# MATLAB-compatibility layer, 101 points). Needs `octave-cli` and python3:
#   apt-get install -y octave octave-fuzzy-logic-toolkit
# Each ref is cross-checked against the clean-room model ../shared/oracle/mlref.py; the script
# prints max |octave - mlref| / output range per output and fails if it exceeds 1e-10 (the
# conformance tolerance of issue #2; fis-format.md §6 recommends 1e-12 x range).
# The shared folder is ../shared, overridable with FUZZYMOOR_SHARED. Re-runnable: it only
# rewrites the files named above.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shared="${FUZZYMOOR_SHARED:-$root/../shared}"
oracle="$shared/oracle"
regen=0
models=()
for a in "$@"; do
  case "$a" in
    --regen-inputs) regen=1 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) echo "make_fis_refs.sh: unknown option $a" >&2; exit 2 ;;
    *) models+=("$a") ;;
  esac
done
if [[ ${#models[@]} -eq 0 ]]; then
  models=("$root"/fis/*.fis)
fi
[[ -x "$oracle/octave_eval.sh" ]] || { echo "make_fis_refs.sh: $oracle/octave_eval.sh not found (set FUZZYMOOR_SHARED)" >&2; exit 1; }
command -v octave-cli >/dev/null || { echo "make_fis_refs.sh: octave-cli not found: apt-get install -y octave octave-fuzzy-logic-toolkit" >&2; exit 1; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT

# Deterministic input rows for a 2-input controller SD in [0, 1.5], rate in [-1, 1]:
#  * an 11 x 11 grid over both ranges (includes the four corners),
#  * every (SD, rate) pair of MF vertices (term centres) and of the crossovers between them,
#  * 40 uniform random points in range (Python's Mersenne Twister, seed 20261212),
#  * 8 out-of-range rows (SD < 0, SD > 1.5, |rate| > 1, both, far outside).
gen_inputs() { # $1 = number of terms per input, $2 = output file
  python3 - "$1" "$2" <<'PY'
import random, sys
n, path = int(sys.argv[1]), sys.argv[2]
rows = []
def add(a, b):
    rows.append((round(a, 12), round(b, 12)))
for i in range(11):
    for j in range(11):
        add(1.5 * i / 10, -1 + 2 * j / 10)
# vertices (k/(n-1)) and crossovers ((k+1/2)/(n-1)) of the SD terms on [0, 1] and rate terms on [-1, 1]
sd_pts = [k / (2 * (n - 1)) for k in range(2 * (n - 1) + 1)]
rate_pts = [-1 + 2 * k / (2 * (n - 1)) for k in range(2 * (n - 1) + 1)]
for a in sd_pts[::2]:
    for b in rate_pts[::2]:
        add(a, b)
for a, b in zip(sd_pts[1::2], rate_pts[1::2]):
    add(a, b)
rng = random.Random(20261212)
for _ in range(40):
    add(rng.uniform(0, 1.5), rng.uniform(-1, 1))
for a, b in [(-0.05, 0.0), (1.8, 0.3), (3.0, 0.0), (0.5, 1.4), (0.5, -2.5), (2.2, 1.7), (10.0, -10.0), (-1.0, 5.0)]:
    add(a, b)
with open(path, "w") as f:
    for a, b in rows:
        f.write("%r,%r\n" % (a + 0.0, b + 0.0))
PY
}

status=0
for fis in "${models[@]}"; do
  name="$(basename "$fis" .fis)"
  dir="$(dirname "$fis")"
  in="$dir/$name.in.csv"; ref="$dir/$name.ref.csv"
  if [[ $regen -eq 1 || ! -f "$in" ]]; then
    nterms="$(sed -n 's/^NumMFs=\([0-9]*\).*/\1/p' "$fis" | head -n 1)"
    gen_inputs "$nterms" "$in"
    echo "wrote $in ($(wc -l < "$in") rows)"
  fi
  "$oracle/octave_eval.sh" "$fis" "$in" "$tmp/$name.oct.csv"
  python3 "$oracle/mlref.py" "$fis" "$in" "$tmp/$name.mlref.csv"
  # Compare the two engines per output column, relative to the output ranges read from the .fis.
  if ! python3 - "$fis" "$tmp/$name.oct.csv" "$tmp/$name.mlref.csv" <<'PY'
import re, sys
fis, a, b = sys.argv[1:4]
text = open(fis).read()
ranges = []
for sec in re.findall(r"\[Output\d+\](.*?)(?=\n\[|\Z)", text, re.S):
    lo, hi = map(float, re.search(r"Range\s*=\s*\[([^\]]*)\]", sec).group(1).split())
    ranges.append(hi - lo)
ra = [list(map(float, l.split(","))) for l in open(a) if l.strip()]
rb = [list(map(float, l.split(","))) for l in open(b) if l.strip()]
assert len(ra) == len(rb), "row counts differ"
worst = 0.0
for j, rng in enumerate(ranges):
    d = max(abs(x[j] - y[j]) for x, y in zip(ra, rb)) / (rng if rng > 0 else 1.0)
    worst = max(worst, d)
    print("  output %d: max |octave - mlref| / range = %.3g over %d rows" % (j + 1, d, len(ra)))
sys.exit(0 if worst <= 1e-10 else 1)
PY
  then
    echo "make_fis_refs.sh: $name: octave and mlref disagree beyond 1e-10 x range; $ref not written" >&2
    status=1
    continue
  fi
  cp "$tmp/$name.oct.csv" "$ref"
  echo "wrote $ref"
done
exit $status
