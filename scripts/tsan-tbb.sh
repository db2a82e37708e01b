#!/usr/bin/env bash
# Builds oneTBB with ThreadSanitizer and installs it into DEST (`make test-tsan` uses build-tsan/tbb).
#   scripts/tsan-tbb.sh DEST
# Debian's libtbb12 is not built with TSan, so TSan cannot see TBB's own synchronisation and
# reports races between TBB's worker threads and the code they run (docs/reliability.md,
# Sanitizers). This builds the very version Debian 12 ships (libtbb-dev 2021.8.0-2+deb12u1),
# from the upstream tarball in Debian's archive, checked against the SHA-256 of its .dsc, with
# oneTBB's own option TBB_SANITIZE=thread; without its tests and without tbbmalloc (ironbag
# does not use it). Debian's patches are not applied: they concern other architectures, the
# tests, and warnings made errors (TBB_STRICT=OFF below keeps them warnings).
# GCC warns (-Wtsan) that TSan does not model the atomic_thread_fence of TBB's wait and notify
# code: it can only miss synchronisation there, so report a race that is none, never hide one.
# Environment: JOBS (parallel compile jobs, default: the number of cores); CMake's own
# CMAKE_CXX_COMPILER_LAUNCHER (e.g. ccache) applies.
# DEST/tsan-tbb.stamp is written last: a DEST without it holds no complete build.
set -euo pipefail

VERSION=2021.8.0
DEBIAN_VERSION=2021.8.0-2+deb12u1
TARBALL=onetbb_${VERSION}.orig.tar.xz
URL=http://deb.debian.org/debian/pool/main/o/onetbb/${TARBALL}
# From onetbb_${DEBIAN_VERSION}.dsc (Checksums-Sha256), beside the tarball in the archive.
SHA256=7e9111b8bb59c8800bf6d0b06afe7b0891937443d2dae1ee1101c8e2ede6a7ef

if [ $# -ne 1 ]; then
  echo "usage: $0 DEST   (e.g. build-tsan/tbb)" >&2
  exit 2
fi
mkdir -p "$1"
DEST=$(cd "$1" && pwd)
STAMP="$DEST/tsan-tbb.stamp"
JOBS=${JOBS:-$(nproc)}
# Download, sources and build beside DEST; removed once DEST holds the installed library.
WORK="$DEST.work"

say() { echo "tsan-tbb: $*"; }
fail() { echo "tsan-tbb: error: $*" >&2; exit 1; }

for tool in cmake make sha256sum tar xz; do
  command -v "$tool" >/dev/null || fail "needs '$tool' (bash scripts/setup.sh installs it)"
done

rm -rf "$WORK"
mkdir -p "$WORK"
say "downloading $URL"
if command -v curl >/dev/null; then
  curl -fsSL --retry 3 -o "$WORK/$TARBALL" "$URL" || fail "cannot download $URL"
elif command -v wget >/dev/null; then
  wget -q --tries=3 -O "$WORK/$TARBALL" "$URL" || fail "cannot download $URL"
else
  fail "needs curl or wget to download $URL (bash scripts/setup.sh installs curl)"
fi
actual=$(sha256sum "$WORK/$TARBALL" | cut -d' ' -f1)
[ "$actual" = "$SHA256" ] ||
  fail "$WORK/$TARBALL: SHA-256 is $actual, expected $SHA256 (onetbb_${DEBIAN_VERSION}.dsc); not building it"
say "$TARBALL: SHA-256 matches onetbb_${DEBIAN_VERSION}.dsc"

tar -xJf "$WORK/$TARBALL" -C "$WORK"
SRC="$WORK/oneTBB-$VERSION"
[ -f "$SRC/CMakeLists.txt" ] || fail "$TARBALL: no oneTBB-$VERSION/CMakeLists.txt inside"

say "configuring oneTBB $VERSION with TBB_SANITIZE=thread (RelWithDebInfo) for $DEST"
# TBB_STRICT=OFF: GCC 12 warns in TBB 2021.8's sources, which -Werror would make fatal
# (Debian's warning-flags.patch turns the same warnings back into warnings).
# Without hwloc TBB builds no tbbbind, which only NUMA and hybrid-core constraints need.
cmake -S "$SRC" -B "$WORK/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_INSTALL_PREFIX="$DEST" -DCMAKE_INSTALL_LIBDIR=lib \
      -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF \
      -DTBBMALLOC_BUILD=OFF -DTBB_DISABLE_HWLOC_AUTOMATIC_SEARCH=ON >"$WORK/configure.log" ||
  { cat "$WORK/configure.log" >&2; fail "configuring oneTBB failed (log above)"; }
say "building (-j $JOBS)"
cmake --build "$WORK/build" -j "$JOBS"
cmake --install "$WORK/build" >/dev/null

echo "oneTBB $VERSION (Debian $DEBIAN_VERSION, $TARBALL sha256 $SHA256) built with TBB_SANITIZE=thread" >"$STAMP"
rm -rf "$WORK"
say "installed into $DEST (CMake package: $DEST/lib/cmake/TBB)"
