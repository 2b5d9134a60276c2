#!/usr/bin/env bash
# Installs catf into a temporary prefix, builds examples/embed_query against the installed
# CMake package (find_package(catf)), and checks its answers on the bundled demo town.
set -euo pipefail
source_dir=$2
# shellcheck source=tests/install_example.sh
source "$(dirname "$0")/install_example.sh"
install_example "$1" "$source_dir" embed_query
out=$("$work/build/embed_query" "$source_dir/data/maps/demo_town.geojson" 0 0 100 100 -100 1.5)
expected=$'0,0,1\n100,100,0\n-100,1.5,1'
if [ "$out" != "$expected" ]; then
  echo "unexpected output from the embedded example:"; echo "$out"; exit 1
fi
echo "embedded example built against the installed package and answered correctly"

# The installed tool: catf answers without libtorch, and catf-predict (started by catf) finds the
# bundled model in PREFIX/share/catf/models, or where CATF_MODEL_DIR says, wherever it is run.
cd "$work"
bin="$work/prefix/bin"
[ "$("$bin/catf" query --map "$source_dir/data/maps/demo_town.geojson" --xy 0 0)" = $'x,y,drivable\n0,0,1' ] ||
  { echo "the installed catf query answered wrongly"; exit 1; }
if ldd "$bin/catf" | grep -q torch; then echo "the installed catf links libtorch"; exit 1; fi
[ -f "$work/prefix/share/catf/models/catf_cpu.catf" ] || { echo "the default model is not installed"; exit 1; }
"$bin/catf" demo --out "$work/demo" --pngs 1 > "$work/demo.log" 2>&1 ||
  { echo "the installed catf demo failed:"; cat "$work/demo.log"; exit 1; }
mkdir -p "$work/models"
cp "$work/prefix/share/catf/models/catf_cpu.catf" "$work/models/mine.catf"
CATF_MODEL_DIR="$work/models" "$bin/catf" demo --model mine --out "$work/demo2" --pngs 0 > "$work/demo2.log" 2>&1 ||
  { echo "CATF_MODEL_DIR was not used:"; cat "$work/demo2.log"; exit 1; }
if CATF_MODEL_DIR="$work/models" "$bin/catf" demo --model nowhere --out "$work/demo3" > "$work/demo3.log" 2>&1; then
  echo "a missing model was not an error"; exit 1
fi
grep -q "no model 'nowhere'" "$work/demo3.log" || { echo "unclear error:"; cat "$work/demo3.log"; exit 1; }
echo "the installed catf and catf-predict found their data and models"
