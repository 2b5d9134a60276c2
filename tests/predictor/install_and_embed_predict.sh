#!/usr/bin/env bash
# Installs catf into a temporary prefix, builds examples/embed_predict against the installed
# CMake package (no torch headers needed), and checks its constant-velocity answers on the bundled
# demo town with two hand-made vehicles.
set -euo pipefail
source_dir=$2
# shellcheck source=tests/install_example.sh
source "$(dirname "$0")/../install_example.sh"
install_example "$1" "$source_dir" embed_predict
# Vehicle 1 drives east at 10 m/s along y = -2, vehicle 2 west at 5 m/s along y = 2, frames 0..20.
{
  echo "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width"
  for f in $(seq 0 20); do
    echo "1,$f,$((f * 100)),car,$(awk "BEGIN{print -100 + $f}"),-2,10,0,0,4.5,1.8"
    echo "2,$f,$((f * 100)),car,$(awk "BEGIN{print 100 - 0.5 * $f}"),2,-5,0,3.141592653589793,4.5,1.8"
  done
} > "$work/tracks.csv"
out=$("$work/build/embed_predict" cv "$source_dir/data/maps/demo_town.geojson" "$work/tracks.csv" 20)
# At frame 20: vehicle 1 at x = -80, after 50 steps of 1 m: -30; vehicle 2 at 90, after 50 of 0.5 m: 65.
expected=$'1,1.000,-30.000,-2.000\n2,1.000,65.000,2.000'
if [ "$out" != "$expected" ]; then
  echo "unexpected output from the embedded predictor:"; echo "$out"; exit 1
fi
echo "embedded predictor built against the installed package and answered correctly"
# The bundled default model, found beside the installed library (PREFIX/share/catf/models).
out=$("$work/build/embed_predict" default "$source_dir/data/maps/demo_town.geojson" "$work/tracks.csv" 20)
[ "$(echo "$out" | wc -l)" = 2 ] || { echo "the default model did not predict both vehicles:"; echo "$out"; exit 1; }
echo "the installed library found its default model"
