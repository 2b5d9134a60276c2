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
# CLI tests already run here. Tests that spend their time training in libtorch's kernels are left
# to the plain run too: a model learning (77 s here), the default model beating constant
# velocity (50 s), two ranks training together (84 s) or one waiting for a missing peer (41 s),
# training killed and resumed (46 s), calibrating (51 s), joining an ensemble (40 s) and a
# train-then-predict journey (22 s; 2026-12-24). The code they drive around the kernels
# (checkpoints, the resume state, calibration, prediction) runs here in the other tests and the
# fuzzers. Together they keep CI within its 30 minutes.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE pipeline \
  -E 'install_and_embed|PredictorNetworks.ATinyBatchOverfits|CliEval.DefaultModelBeatsConstantVelocityAndTheFilterHelps|CliDistributed.TwoRanksEndWithTheWeightsOfOneProcess|CrashSafety.KilledTrainingResumesFromTheLastSavedEpoch|CliCalibrate.MeasuresRankConfidencesAndTheCalibratedModelEvaluates|CliEnsemble.JoinsModelsThatThenEvaluateAndRefusesTraining|CliDistributed.AMissingPeerEndsTheRankWithAClearError|PredictorCli.TrainOneEpochThenPredictEveryAgentAtAFrame'
