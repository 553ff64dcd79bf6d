#!/usr/bin/env bash
# Measures how a limbnav executable treats inputs beyond its resource limits
# (docs/reliability.md "Resource limits"): a PNG whose header declares
# 20,000 x 20,000 px, a limb-points file of 10^7 lines (streamed through a
# named pipe, nothing on disk), and a frame with every pixel lit (one
# full-width segment per row). For each: exit status, the first line of its
# message, wall time and peak resident memory from /usr/bin/time -v.
#   bash scripts/resource_limits.sh [build/apps/limbnav] [points_lines]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=$(realpath "${1:-build/apps/limbnav}")
LINES=${2:-10000000}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
EXAMPLE=$PWD/datasets/examples/recorded
CAMERA=$PWD/calibration/cameras/aastr_default.yaml

measure() {  # name, then the command
  local name=$1
  shift
  set +e
  /usr/bin/time -v "$@" > "$WORK/$name.out" 2> "$WORK/$name.err"
  local rc=$?
  set -e
  local wall rss message
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$WORK/$name.err")
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$WORK/$name.err")
  message=$(grep -v -e '^\s' -e '^Command' "$WORK/$name.err" "$WORK/$name.out" -h | head -1 | cut -c1-150)
  printf '| %s | %s | %s | %.0f MiB | %s |\n' "$name" "$rc" "$wall" "$(awk -v k="$rss" 'BEGIN { print k / 1024 }')" "$message"
}

echo "| input | exit | wall (m:ss) | peak RSS | first line of output |"
echo "| --- | --- | --- | --- | --- |"

# 1. A valid 16-bit PNG of 20000 x 20000 px, every pixel 0 (about 0.8 MB on
# disk, 800 MB decoded).
mkdir -p "$WORK/png/images/nominal"
cp "$EXAMPLE/frames.csv" "$EXAMPLE/calibration.yaml" "$WORK/png/"
/usr/bin/python3 - "$WORK/png/images/nominal/0000.png" <<'PY'
import struct, sys, zlib
side = 20000
def chunk(kind, data):
    return (struct.pack(">I", len(data)) + kind + data +
            struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff))
z = zlib.compressobj(9)
row = bytes(1 + 2 * side)  # filter byte 0, then 16-bit zeros
idat = b"".join(z.compress(row) for _ in range(side)) + z.flush()
with open(sys.argv[1], "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n")
    f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", side, side, 16, 0, 0, 0, 0)))
    f.write(chunk(b"IDAT", idat))
    f.write(chunk(b"IEND", b""))
PY
measure "png_20000x20000" "$BIN" process --quiet --dataset "$WORK/png" --images nominal --out "$WORK/png_out"

# 2. A limb-points file of $LINES lines through a named pipe.
mkfifo "$WORK/points.fifo"
( timeout 300 sh -c "(echo u_px,v_px; yes 512.25,300.125 | head -n $LINES) > '$WORK/points.fifo'" 2>/dev/null || true ) &
measure "points_${LINES}_lines" "$BIN" locate --points "$WORK/points.fifo" --camera "$CAMERA"
wait

# 3. Every pixel of frame 0 lit: 1024 segments of 1024 px.
{
  echo "frame,row,col_start,length"
  for ((row = 0; row < 1024; ++row)); do echo "0,$row,0,1024"; done
} > "$WORK/lit.segments.csv"
measure "every_pixel_lit" "$BIN" process --quiet --dataset "$EXAMPLE" --images seq \
  --pipeline overexposed --frame_exposure_ms 200 --frames 0 --segments "$WORK/lit.segments.csv" --out "$WORK/lit_out"
