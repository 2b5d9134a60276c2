#!/usr/bin/env bash
# scripts/fig4.sh on the shared EP1 recording with constant velocity in two panels: both
# pictures written, each two panels wide (skips, exit 77, without the shared data).
#   fig4_quick.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
[ -f "$source/../shared/data/interaction/maps/DR_USA_Intersection_EP1.osm" ] || { echo "no shared data: skipped"; exit 77; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
CATF=$build/bin/catf bash "$source/scripts/fig4.sh" "$out" a=cv b=cv 2> "$out/log" || { cat "$out/log"; exit 1; }
for case in straight turning; do
  python3 - "$out/fig4_$case.png" <<'PY'
import struct, sys
head = open(sys.argv[1], "rb").read(24)
assert head[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
width, height = struct.unpack(">II", head[16:24])
assert (width, height) == (2 * 420 + 4, 420), (width, height)
PY
done
grep -q "straight: agent" "$out/log" && grep -q "turning: agent" "$out/log"
echo "fig4: both cases drawn"
