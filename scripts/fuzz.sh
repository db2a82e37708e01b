#!/usr/bin/env bash
# Fuzzes one parser: scripts/fuzz.sh TARGET SECONDS [libFuzzer options...]
#   TARGET: pcd ply xyz depth_png intrinsics model config catalog (tests/fuzz/fuzz_TARGET.cpp)
# Builds the libFuzzer targets with Clang in $FUZZ_BUILD (default build-fuzz) when needed, writes
# the generated seeds once, and runs the target for SECONDS (or FUZZ_RUNS executions, when set,
# whichever ends first) over its seeds: tests/fuzz/seeds/TARGET, $FUZZ_BUILD/seeds/TARGET and the
# corpus it keeps growing in $FUZZ_BUILD/corpus/TARGET. A crash, a leak, a failed invariant, an
# input slower than 10 s or an allocation above 512 MB stops it and leaves the input in
# $FUZZ_BUILD/artifacts/TARGET/; copy it to tests/fuzz/regressions/TARGET/ once fixed, so that
# the test suite keeps running it (docs/reliability.md). The run's log: $FUZZ_BUILD/logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then
  echo "usage: $0 TARGET SECONDS [libFuzzer options...]" >&2
  exit 2
fi
target=$1 seconds=$2
shift 2
B=${FUZZ_BUILD:-build-fuzz}
if [ ! -f "tests/fuzz/fuzz_${target}.cpp" ]; then
  echo "fuzz: unknown target '$target' (see tests/fuzz/fuzz_*.cpp)" >&2
  exit 2
fi
command -v clang++ >/dev/null || { echo "fuzz: needs clang++ (scripts/setup.sh installs clang libclang-rt-14-dev)" >&2; exit 1; }

export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
if [ ! -f "$B/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIRONBAG_BUILD_FUZZ=ON \
    -DIRONBAG_BUILD_TESTS=OFF -DIRONBAG_BUILD_BENCH=OFF -DIRONBAG_BUILD_CLI=OFF -DIRONBAG_BUILD_PYTHON=OFF \
    "${launcher[@]}" >/dev/null
fi
# One build at a time in the folder (two fuzzers may be started at once).
(
  flock 9
  cmake --build "$B" -j "${JOBS:-$(nproc)}" --target "fuzz_${target}" fuzz_make_seeds
  [ -d "$B/seeds" ] || "$B/tests/fuzz/fuzz_make_seeds" "$B/seeds"
) 9>"$B/.build.lock"

corpus="$B/corpus/$target" artifacts="$B/artifacts/$target/"
mkdir -p "$corpus" "$artifacts" "$B/logs"
seeds=(tests/fuzz/seeds/"$target" "$B/seeds/$target" tests/fuzz/regressions/"$target")
dirs=()
for d in "${seeds[@]}"; do [ -d "$d" ] && dirs+=("$d"); done
log="$B/logs/${target}-$(date -u +%Y%m%dT%H%M%SZ).log"
echo "fuzz: $target for ${seconds}s${FUZZ_RUNS:+ or $FUZZ_RUNS runs}; log $log"
set +e
nice -n "${FUZZ_NICE:-5}" "$B/tests/fuzz/fuzz_${target}" -max_total_time="$seconds" -runs="${FUZZ_RUNS:--1}" \
  -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 \
  -artifact_prefix="$artifacts" "$@" "$corpus" "${dirs[@]}" 2>&1 | tee "$log" | grep -v -E '^#[0-9]+.*(NEW|REDUCE|pulse)' 
rc=${PIPESTATUS[0]}
echo "fuzz: $target exited $rc ($(grep -c . "$log") log lines; last status:"
grep -E '^#[0-9]+' "$log" | tail -1
echo ")"
exit "$rc"
