#!/usr/bin/env bash
# The paper's Fig. 4 on a held-out real recording: one car going straight and one turning, each
# model's K = 3 most confident hypotheses (confidences renormalised over the three) drawn over
# the raster with the true future, one panel per model, one PNG per case.
#   bash scripts/fig4.sh [OUT_DIR] [LABEL=MODEL]...
#   bash scripts/fig4.sh docs/images cv=cv mtp=build/table1/models/interaction.mtp.s1.catf catf=catf_cpu
# Defaults: docs/images, then cv and catf_cpu. MAP and TRACKS choose the recording (default
# DR_USA_Intersection_EP1's vehicle_tracks_000, a location the bundled models never trained
# on); CATF the binary. The cars: among those seen 1 s before and 5 s after a frame, moving
# faster than 4 m/s, the straightest (heading change under 5 degrees) and the sharpest turn
# (over 60 degrees), the first in the file of each; their ids and frames go to stderr.
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
out=${1:-docs/images}
[ $# -gt 0 ] && shift
models=("$@")
[ ${#models[@]} -gt 0 ] || models=(cv=cv catf=catf_cpu)
data=../shared/data/interaction
map=${MAP:-$data/maps/DR_USA_Intersection_EP1.osm}
tracks=${TRACKS:-$data/recorded_trackfiles/DR_USA_Intersection_EP1/vehicle_tracks_000.csv.gz}
for f in "$map" "$tracks"; do [ -f "$f" ] || { echo "fig4: no $f (the shared data)" >&2; exit 1; }; done
export OMP_WAIT_POLICY=PASSIVE
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"

# The two cases: "NAME AGENT FRAME" lines.
python3 - "$tracks" > "$tmp/cases" <<'PY'
import csv, gzip, math, sys
tracks = {}
with gzip.open(sys.argv[1], "rt") as f:
    for r in csv.DictReader(f):
        tracks.setdefault(r["track_id"], {})[int(r["frame_id"])] = (float(r["vx"]), float(r["vy"]), float(r["psi_rad"]))
found = {}
for tid, states in tracks.items():
    for frame in sorted(states)[10:-50:10]:
        if frame - 10 not in states or frame + 50 not in states: continue
        vx, vy, psi = states[frame]
        if math.hypot(vx, vy) < 4.0: continue
        turn = abs((states[frame + 50][2] - psi + math.pi) % (2 * math.pi) - math.pi)
        case = "straight" if turn < math.radians(5) else "turning" if turn > math.radians(60) else None
        if case and case not in found: found[case] = (tid, frame)
    if len(found) == 2: break
for case in ("straight", "turning"):
    if case not in found: sys.exit("fig4: no car " + case + " in " + sys.argv[1])
    print(case, *found[case])
PY
while read -r case agent frame; do
  echo "fig4: $case: agent $agent at frame $frame" >&2
  flags=()
  for lm in "${models[@]}"; do
    label=${lm%%=*} model=${lm#*=}
    "$catf" predict --map "$map" --tracks "$tracks" --frame "$frame" --model "$model" --out "$tmp/$label.csv" > /dev/null
    awk -F, 'NR == 1 || $3 < 3' "$tmp/$label.csv" > "$tmp/$label.k3.csv"  # modes 0-2: the three most confident
    flags+=(--pred "$tmp/$label.k3.csv" --label "$label")
  done
  "$catf" render --map "$map" --tracks "$tracks" --agent "$agent" --frame "$frame" --size 420 --resolution 0.15 \
    --renormalize "${flags[@]}" --out "$out/fig4_$case.png"
done < "$tmp/cases"
