#!/usr/bin/env bash
# Builds the project and its tests with AddressSanitizer and UndefinedBehaviorSanitizer into
# build-asan/ and runs the whole test suite there. Any sanitizer report fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/configure_sanitized.sh
configure_sanitized build-asan Asan address,undefined -fno-sanitize-recover=all
cmake --build build-asan -j"$(nproc)"
# Leak checking stays on; halt_on_error makes a report fail the test that caused it.
export ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp
# The scripts' pipelines (label `pipeline`) test bash and Python around catf commands that the
# CLI tests already run here. Two tests that check how well a model learns or predicts are left
# to the plain run too: under the sanitizers they took 77 and 50 s, and the training and
# evaluation code they drive runs here in the other tests. Both keep CI within its 30 minutes.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE pipeline \
  -E 'install_and_embed|PredictorNetworks.ATinyBatchOverfits|CliEval.DefaultModelBeatsConstantVelocityAndTheFilterHelps'
