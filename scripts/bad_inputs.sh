#!/usr/bin/env bash
# Feeds `ironbag classify` and `ironbag train` a set of bad inputs and prints, as a Markdown
# table, the exit code and the first line of what each printed on stderr (docs/reliability.md,
# "Bad inputs and what the command says"). Usage: scripts/bad_inputs.sh [BUILD] (default build).
set -uo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
IRONBAG="$PWD/$B/apps/cli/ironbag"
[ -x "$IRONBAG" ] || { echo "bad_inputs: build the command first ($IRONBAG)" >&2; exit 1; }
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"

"$IRONBAG" dataset shapes --quiet --out shapes --shapes box,sphere,cylinder --scans-per-class 12 --seed 3 >/dev/null
"$IRONBAG" train --quiet --data shapes --out model.ibm >/dev/null 2>&1 || { echo "bad_inputs: training failed" >&2; exit 1; }
good=$(find shapes -name '*.pcd' | sort | head -1)

python3 - <<'EOF'
import struct, zlib, random
def w(name, data):
    open(name, "wb").write(data if isinstance(data, bytes) else data.encode())
pcd = lambda n, data: f"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
w("empty.pcd", b"")
random.seed(1); w("garbage.pcd", bytes(random.randrange(256) for _ in range(1000)))
w("four-billion.pcd", (pcd(4000000000, "binary").encode() + b"\0" * 1024)[:1024])
w("bad-lzf.pcd", pcd(10, "binary_compressed").encode() + struct.pack("<II", 8, 120) + b"\xff" * 8)
w("no-z.pcd", "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0\n")
w("points-mismatch.pcd", pcd(5, "ascii").replace("POINTS 5", "POINTS 6") + "0 0 1\n" * 5)
ply = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n"
w("list-2g.ply", ply.encode() + b"\0" * 12 + struct.pack("<I", 2**31) + b"\0" * 16)
w("no-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n")
w("truncated-be.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\nproperty float z\nend_header\n".encode() + b"\0" * 30)
w("bad-number.xyz", "0 0 1\n0 zero 1\n")
w("far-point.xyz", "".join(f"{0.001*(i%10)} {0.001*(i//10)} 1\n" for i in range(100)) + "1e30 0 1\n")
w("km-wide.xyz", "".join(f"{cx + 0.002*(i%20)} {cy + 0.002*(i//20)} {cz + 0.0004*(i%7)}\n"
                         for cx, cy, cz in ((0.01, 0.01, 1.01), (1000.01, 0.01, 1.01), (0.01, 1000.01, 1000.01)) for i in range(400)))
w("three-points.xyz", "0 0 1\n0 1 1\n1 0 1\n")
def png(width, height, bits=16, colour=0, idat=b"\0" * 8, ihdr_crc=True):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) if ihdr_crc else 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bits, colour, 0, 0, 0)) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")
w("huge-side.png", png(60000, 60000))
w("huge-for-its-size.png", png(4096, 4096))
w("rgb8.png", png(4, 4, 8, 2, zlib.compress(b"\0" * (4 * 13))))
w("truncated.png", png(64, 48, idat=zlib.compress(b"\0" * (48 * 129)))[:60])
w("sidecar.png", png(4, 4, idat=zlib.compress(b"\0" * (4 * 9))))
w("sidecar.json", '{"fx": -525}')
w("sidecar-bad.png", png(4, 4, idat=zlib.compress(b"\0" * (4 * 9))))
w("sidecar-bad.json", '{"fx": 525,')
w("scan.foo", "0 0 1\n")
m = open("model.ibm", "rb").read()
w("model-truncated.ibm", m[: len(m) // 2])
flipped = bytearray(m); flipped[len(m) // 2] ^= 0x10; w("model-flipped.ibm", bytes(flipped))
w("model-future.ibm", m[:8] + struct.pack("<I", 99) + m[12:])  # a format version from the future
w("model-not.ibm", pcd(1, "ascii") + "0 0 1\n")
w("model-empty.ibm", b"")
w("model.ibm.tmp-4711-0", m[: len(m) // 3])
w("bad-json.json", '{"codebook": {"words": 100,}')
w("unknown-key.json", '{"codebook": {"wrods": 100}}')
w("one-word.json", '{"codebook": {"words": 1}}')
w("negative-cell.json", '{"ndt": {"cell_size_m": -0.05}}')
w("string-value.json", '{"knn": {"neighbours": "17"}}')
w("tiny-radius.json", '{"iron": {"radius_m": 1e-12}}')
w("huge-words.json", '{"codebook": {"words": 2000000000, "seed_factor": 1}}')
w("array.json", '[1, 2, 3]')
EOF
mkdir -p dir.pcd

echo "| command | input | exit | message (first line of stderr) |"
echo "|---|---|---|---|"
row() {  # row DESCRIPTION ARGS...
  local what=$1
  shift
  timeout 600 "$IRONBAG" "$@" >/dev/null 2>err.txt
  local rc=$? err
  err=$(grep -v '^$' err.txt | head -1)
  echo "| \`$1\` | $what | $rc | ${err//|/\\|} |"
}
for f in missing.pcd empty.pcd garbage.pcd four-billion.pcd bad-lzf.pcd no-z.pcd points-mismatch.pcd list-2g.ply \
         no-end-header.ply truncated-be.ply bad-number.xyz far-point.xyz km-wide.xyz three-points.xyz huge-side.png \
         huge-for-its-size.png rgb8.png truncated.png sidecar.png sidecar-bad.png scan.foo dir.pcd; do
  row "$f" classify --model model.ibm "$f"
done
for m in missing.ibm model-empty.ibm model-truncated.ibm model-flipped.ibm model-future.ibm model-not.ibm \
         model.ibm.tmp-4711-0; do
  row "--model $m" classify --model "$m" "$good"
done
for c in bad-json.json unknown-key.json one-word.json negative-cell.json string-value.json array.json \
         tiny-radius.json huge-words.json; do
  row "--config $c" train --quiet --data shapes --out out.ibm --config "$c"
done
row "--data missing/" train --quiet --data missing --out out.ibm
row "--data a folder without scans" train --quiet --data dir.pcd --out out.ibm
