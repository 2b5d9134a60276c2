# Sourced by sanitize.sh and tsan.sh: configure_sanitized DIR TYPE SANITIZERS [COMPILE FLAGS...]
# configures a build of catf with -fsanitize=SANITIZERS into DIR. -O1 with line tables only: the
# cheapest build that still reports with file and line. No benchmarks, and no Python package (a
# sanitized extension module only loads into an interpreter started with the runtime preloaded).
configure_sanitized() {
  local dir=$1 type=$2 sanitizers=$3
  shift 3
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE="$type" \
    -DCMAKE_CXX_FLAGS="-O1 -g1 -fsanitize=$sanitizers ${*:+$* }-fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=$sanitizers" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=$sanitizers" \
    -DCATF_BUILD_BENCH=OFF -DCATF_BUILD_PYTHON=OFF > /dev/null
}
