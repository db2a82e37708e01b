#!/usr/bin/env bash
# Figures of the virtual sensor for docs/sim.md: per-view render time on one thread, and the
# time, size and points per scan of the quick and paper presets. Renders into /tmp only (never
# into the repository: the models' licences forbid committing anything rendered from them).
#   scripts/bench_dataset.sh [BUILD_DIR] [quick|paper|views|all]
set -euo pipefail
BUILD=${1:-build-sim}
WHAT=${2:-all}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CLI="$ROOT/$BUILD/apps/cli/ironbag"
CATALOG="$ROOT/../shared/data/sweethome3d-classes.tsv"
[ -x "$CLI" ] || { echo "build the ironbag command first ($CLI)"; exit 1; }

views() {  # single-thread render time per view, one class of person models, both sensor modes
  local res fmt
  for spec in vga:pcd vga:png qvga:pcd; do
    res=${spec%:*} fmt=${spec#*:}
    local out=/tmp/ironbag-bench-views-$res-$fmt
    rm -rf "$out"
    # 1 scan first: the model loading time, subtracted below
    local t0 t1
    t0=$( { /usr/bin/time -f "%U" "$CLI" dataset sweethome3d --catalog "$CATALOG" --out "$out" --classes human \
            --scans-per-class 1 --threads 1 --resolution "$res" --format "$fmt" --quiet >/dev/null; } 2>&1 | tail -1)
    t1=$( { /usr/bin/time -f "%U" "$CLI" dataset sweethome3d --catalog "$CATALOG" --out "$out" --classes human \
            --scans-per-class 201 --threads 1 --resolution "$res" --format "$fmt" --quiet >/dev/null; } 2>&1 | tail -1)
    echo "$res $fmt: $(echo "($t1 - $t0) * 1000 / 200" | bc -l | xargs printf "%.1f") ms CPU per view (one thread, human class; user time, robust on a shared machine)"
    rm -rf "$out"
  done
}

preset() {  # $1 = quick|paper
  local out=/tmp/sh3d-$1 unk=/tmp/sh3d-$1-unknown
  rm -rf "$out" "$unk"
  /usr/bin/time -f "$1: %e s wall, %U s user, %M KB peak memory" \
    "$CLI" dataset sweethome3d --catalog "$CATALOG" --out "$out" --unknown-out "$unk" --preset "$1" --quiet
  du -sh "$out" "$unk"
}

case $WHAT in
  views) views ;;
  quick|paper) preset "$WHAT" ;;
  all) views; preset quick; preset paper ;;
  *) echo "usage: $0 [BUILD_DIR] [quick|paper|views|all]"; exit 2 ;;
esac
