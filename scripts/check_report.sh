#!/usr/bin/env bash
# Renders an HTML file with headless Chromium to a PNG and fails when the PNG is missing or
# tiny (a blank or failed render). Usage: scripts/check_report.sh REPORT.html OUT.png
# Chromium runs offline: no network, no first-run, no updates, a throw-away profile.
set -euo pipefail

MIN_PNG_BYTES=${MIN_PNG_BYTES:-20000}  # a rendered report is far larger; a blank page is a few kB
WINDOW=${WINDOW:-1200,1600}

if [ $# -ne 2 ]; then
  echo "usage: $0 REPORT.html OUT.png" >&2
  exit 2
fi
html=$(realpath "$1")
out=$2
[ -f "$html" ] || { echo "check_report: no such file: $html" >&2; exit 1; }
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "check_report: chromium not installed (run scripts/setup.sh)" >&2; exit 1; }

profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
rm -f "$out"
timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$profile" --screenshot="$out" --window-size="$WINDOW" "file://$html" \
  >/dev/null 2>&1 || true

if [ ! -f "$out" ]; then
  echo "check_report: chromium wrote no screenshot for $html" >&2
  exit 1
fi
size=$(stat -c %s "$out")
if [ "$size" -lt "$MIN_PNG_BYTES" ]; then
  echo "check_report: screenshot $out is only $size bytes (blank render?)" >&2
  exit 1
fi
echo "check_report: $out ($size bytes)"
