#!/usr/bin/env bash
# Builds the parts without libtorch (common, map, feasibility) and their test suites with
# ThreadSanitizer into build-tsan/ and runs them; any report of a data race fails the run. The
# suites include GridIndexConcurrency (eight threads sharing one index) and the parallel batch
# queries. The predictor is left out: libtorch and its OpenMP runtime are not instrumented, so
# ThreadSanitizer would report their own synchronisation; its sharing is tested by
# PredictorConcurrency and the Python suite's test_concurrency in the plain run. The suites' tests
# that run the catf command (not built here) are left to the plain and sanitizer runs.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/configure_sanitized.sh
configure_sanitized build-tsan Tsan thread
cmake -S . -B build-tsan -DCATF_TESTS_NEED_CLI=OFF > /dev/null  # no catf tool: its tests are left out
cmake --build build-tsan -j"$(nproc)" --target catf_common_tests catf_map_tests catf_feasibility_tests
export TSAN_OPTIONS=halt_on_error=1:exitcode=66
build-tsan/bin/catf_common_tests --gtest_brief=1
build-tsan/bin/catf_map_tests --gtest_brief=1
build-tsan/bin/catf_feasibility_tests --gtest_brief=1 --gtest_filter='-Cli.*:OctomapExample.*'
