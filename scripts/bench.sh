#!/usr/bin/env bash
# Speed figures for docs/benchmarks.md: per-stage micro-benchmarks and full classifications per
# second on one core, on the quick Sweet Home 3D set (rendered by `make demo`) when present,
# else on generated shapes.
# Usage: scripts/bench.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
IRONBAG="$BUILD/apps/cli/ironbag"
OUT="$BUILD/bench-data"
mkdir -p "$OUT"
echo "== per-stage micro-benchmarks (one thread)"
"$BUILD/bench/bench_stages" --benchmark_min_time=0.5
DATA="$BUILD/demo/sh3d"
if [ ! -d "$DATA" ]; then
  DATA="$OUT/shapes"
  [ -d "$DATA" ] || "$IRONBAG" dataset shapes --out "$DATA" --scans-per-class 300 --quiet
fi
MODEL="$OUT/model.ibm"
echo "== training on $DATA (all cores)"
/usr/bin/time -f "train: %e s wall, peak memory %M KiB" "$IRONBAG" train --data "$DATA" --out "$MODEL" --quiet
for index in scan kdtree; do
  echo "== full classification on one core, $index search"
  /usr/bin/time -f "bench ($index): peak memory %M KiB" "$IRONBAG" bench --model "$MODEL" --data "$DATA" --limit 500 --index "$index"
done
