#!/usr/bin/env bash
# The main job end to end on built-in data: make the quick Sweet Home 3D data set (rendered by
# the virtual depth sensor from Debian's sweethome3d-furniture models) and a background of
# things of no class, then evaluate IRON-BAG on it with the paper's protocol and outlier
# rejection, and print the tables; then whole frames:
# rooms of several objects rendered with ground truth, split into objects and classified
# (`eval-scenes`), and the real Xtion frames of ../shared/data/iron-examples, with pictures.
# Usage: scripts/demo.sh [BUILD_DIR]   (make demo runs setup and the build first)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
IRONBAG="$BUILD/apps/cli/ironbag"
OUT="$BUILD/demo"
CATALOG=../shared/data/sweethome3d-classes.tsv
[ -x "$IRONBAG" ] || { echo "demo: $IRONBAG is missing: run 'make demo' (it builds first)" >&2; exit 1; }
mkdir -p "$OUT"

if [ ! -f "$OUT/sh3d/.complete" ]; then
  rm -rf "$OUT/sh3d" "$OUT/sh3d-unknown"
  echo "== rendering the quick Sweet Home 3D data set into $OUT/sh3d"
  "$IRONBAG" dataset sweethome3d --catalog "$CATALOG" --preset quick --out "$OUT/sh3d" \
    --unknown-out "$OUT/sh3d-unknown" --seed 1
  touch "$OUT/sh3d/.complete"
fi

# Things of no class (lamps, fridges, shelves: data/beyond-catalog.tsv) as a background, which
# the model learns to refuse (docs/method.md §10).
if [ ! -f "$OUT/background/.complete" ]; then
  rm -rf "$OUT/background"
  echo "== rendering 47 models of no class as a background into $OUT/background"
  "$IRONBAG" dataset sweethome3d --catalog data/beyond-catalog.tsv --preset views --scans-per-class 40 \
    --out "$OUT/background" --seed 4 --quiet > /dev/null
  touch "$OUT/background/.complete"
fi

echo "== training one model on all of it, with the background ($OUT/model.ibm)"
"$IRONBAG" train --data "$OUT/sh3d" --background "$OUT/background" --out "$OUT/model.ibm" --seed 1

echo "== evaluating: paper protocol (random 70/30 split), rejection on, unknown classes tested,"
echo "   the background's objects split too (its held-out objects are tested apart)"
"$IRONBAG" eval --data "$OUT/sh3d" --unknown "$OUT/sh3d-unknown" --background "$OUT/background" --protocol random \
  --rounds 3 --seed 1 --json "$OUT/eval.json" --report "$OUT/report.html"

echo "== speed on one core"
"$IRONBAG" bench --model "$OUT/model.ibm" --data "$OUT/sh3d" --limit 300

echo "== whole frames: 8 rendered rooms (3 poses each) and 4 with walls, split and classified"
if [ ! -f "$OUT/scenes/.complete" ]; then
  rm -rf "$OUT/scenes" "$OUT/scenes-walls"
  "$IRONBAG" dataset scenes --catalog "$CATALOG" --out "$OUT/scenes" --scenes 8 --seed 3 --quiet > /dev/null
  "$IRONBAG" dataset scenes --catalog "$CATALOG" --out "$OUT/scenes-walls" --scenes 4 --walls --seed 4 --quiet > /dev/null
  touch "$OUT/scenes/.complete"
fi
"$IRONBAG" eval-scenes --model "$OUT/model.ibm" --data "$OUT/scenes" --report "$OUT/scenes.html" --quiet
"$IRONBAG" eval-scenes --model "$OUT/model.ibm" --data "$OUT/scenes-walls" --report "$OUT/scenes-walls.html" --quiet \
  | tail -n 3
"$IRONBAG" scene --model "$OUT/model.ibm" --out "$OUT/scene-pictures" "$OUT/scenes" > "$OUT/scenes.txt"

echo "== the real frames of ../shared/data/iron-examples (Xtion), pictures in $OUT/iron-examples"
"$IRONBAG" scene --model "$OUT/model.ibm" --out "$OUT/iron-examples" ../shared/data/iron-examples/*.pcd
echo "reports: $OUT/report.html $OUT/scenes.html $OUT/scenes-walls.html; pictures: $OUT/scene-pictures $OUT/iron-examples"
