#!/usr/bin/env bash
# Builds the libFuzzer targets with clang, AddressSanitizer and UndefinedBehaviorSanitizer into
# build-fuzz/, then runs each for FUZZ_SECONDS (default 60) from a seed corpus: the hand-made
# files in tests/data and, when present, the real files in ../shared/data (read in place, never
# copied into the project). A crash, a hang over 10 s on one input, or a sanitizer report fails
# the script; the input that did it is left in build-fuzz/run/<target>/artifacts/. Inputs that
# once failed are kept under tests/fuzz/regressions/<target>/ and always seed that target.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
jobs=${FUZZ_JOBS:-$(nproc)}
shared=../shared/data
targets=(fuzz_lanelet2 fuzz_argoverse2 fuzz_commonroad fuzz_geojson fuzz_index_file fuzz_prediction_csv fuzz_tracks fuzz_zarr fuzz_checkpoint fuzz_gunzip)

mkdir -p build-fuzz
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all" \
  -DCATF_BUILD_FUZZERS=ON -DCATF_BUILD_TESTS=OFF -DCATF_BUILD_BENCH=OFF > build-fuzz/configure.log
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]}" make_index_seed > build-fuzz/build.log 2>&1 ||
  { tail -30 build-fuzz/build.log; exit 1; }

seeds() {  # seeds <target> <dir>: fill the target's seed directory
  local dir=$2
  mkdir -p "$dir"
  # Inputs that once failed a target stay in its corpus for good.
  [ -d "tests/fuzz/regressions/$1" ] && cp "tests/fuzz/regressions/$1"/* "$dir"/
  case $1 in
    fuzz_lanelet2) cp tests/data/maps/*.osm "$dir"/; cp "$shared"/interaction/*.osm "$dir"/ 2>/dev/null || true ;;
    fuzz_argoverse2) cp tests/data/maps/*argoverse2*.json "$dir"/; cp "$shared"/argoverse2/*.json "$dir"/ 2>/dev/null || true ;;
    fuzz_commonroad) cp tests/data/maps/*commonroad*.xml "$dir"/; cp "$shared"/commonroad/*.xml "$dir"/ 2>/dev/null || true ;;
    fuzz_geojson) cp tests/data/maps/*.geojson data/maps/*.geojson "$dir"/ ;;
    fuzz_index_file) build-fuzz/bin/make_index_seed data/maps/demo_town.geojson "$dir" ;;
    fuzz_prediction_csv) cp tests/data/predictions/*.csv "$dir"/ ;;
    fuzz_tracks)  # the first byte picks the reader: 0 INTERACTION CSV, 1 CommonRoad
      for f in tests/data/tracks/*.csv "$shared"/interaction/*.csv; do [ -f "$f" ] && { printf '\x00'; head -c 60000 "$f"; } > "$dir/$(basename "$f")"; done
      for f in "$shared"/interaction/recorded_trackfiles/*/vehicle_tracks_000.csv.gz; do
        [ -f "$f" ] && { printf '\x00'; gzip -dc "$f" | head -c 60000 || true; } > "$dir/$(basename "$(dirname "$f")").csv"
      done
      for f in "$shared"/commonroad/*.xml; do [ -f "$f" ] && { printf '\x01'; head -c 60000 "$f"; } > "$dir/$(basename "$f")"; done ;;
    fuzz_zarr)  # the first byte picks: 0 .zarray metadata, 1 a chunk of the frames array
      for a in "$shared"/l5kit/single_scene.zarr/*/; do
        [ -f "$a/.zarray" ] && { printf '\x00'; cat "$a/.zarray"; } > "$dir/meta_$(basename "$a")"
      done
      [ -f "$shared/l5kit/single_scene.zarr/frames/0" ] && { printf '\x01'; cat "$shared/l5kit/single_scene.zarr/frames/0"; } > "$dir/frames_chunk"
      printf '\x00{"zarr_format":2}' > "$dir/meta_min" ;;
    fuzz_gunzip)  # real gzip files: the INTERACTION and CommonRoad recordings (their first 60 kB)
      for f in "$shared"/interaction/recorded_trackfiles/DR_USA_Intersection_EP0/vehicle_tracks_00[01].csv.gz \
               "$shared"/commonroad/ngsim_us101/USA_US101-1_1_T-1.xml.gz; do
        [ -f "$f" ] && head -c 60000 "$f" > "$dir/$(basename "$f")"
      done
      printf 'x' | gzip -c > "$dir/tiny.gz" ;;
    fuzz_checkpoint) head -c 60000 data/models/catf_cpu.catf > "$dir/model_head"; printf 'CATFMODL' > "$dir/magic" ;;
  esac
  return 0
}

run_one() {
  local target=$1 work=build-fuzz/run/$1
  rm -rf "$work" && mkdir -p "$work/corpus" "$work/artifacts"
  seeds "$target" "$work/seeds"
  [ "$target" = fuzz_zarr ] && [ -d "$shared/l5kit/single_scene.zarr/frames" ] && export CATF_FUZZ_ZARR_ARRAY="$shared/l5kit/single_scene.zarr/frames"
  if build-fuzz/bin/"$target" "$work/corpus" "$work/seeds" -max_total_time="$seconds" -timeout=10 \
       -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 -artifact_prefix="$work/artifacts/" \
       > "$work/log" 2>&1; then
    echo "fuzz: $target ok ($(grep -o 'stat::number_of_executed_units: [0-9]*' "$work/log" | awk '{print $2}') runs in ${seconds}s)"
  else
    echo "fuzz: $target FAILED; input in $work/artifacts/, log:"; tail -40 "$work/log"
    return 1
  fi
}

failed=0
pids=()
for target in "${targets[@]}"; do
  run_one "$target" & pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then wait "${pids[0]}" || failed=1; pids=("${pids[@]:1}"); fi
done
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
exit $failed
