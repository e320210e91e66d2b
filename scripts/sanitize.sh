#!/usr/bin/env bash
# The unit tests (test/unit, test/ros_unit: plain GoogleTest, no roscore) built with AddressSanitizer and
# UndefinedBehaviorSanitizer (DIFFUSION_FACILITATOR_SANITIZE) in a workspace of their own, build-sanitize/, and run there. Any
# finding fails its test. Not part of CI (a second full build would push a CI run past 30 minutes): run it
# before a change to memory handling lands. About 25 minutes on 2 cores from scratch.
#   bash scripts/sanitize.sh            # all unit tests
#   bash scripts/sanitize.sh dataset    # those whose name matches a regular expression
# learning_policy_learns_test is left out (DF_SANITIZE_SKIP, a regular expression; "" runs it): it trains a
# policy to convergence and passes its 900 s limit under ASan (measured: timed out), while the code it runs
# is covered by learning_training_test, learning_model_test and the others.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
pattern="${1:-.}"
skip="${DF_SANITIZE_SKIP-learning_policy_learns_test}"
export DF_WS_DIR="$(cd "$here/.." && pwd)/build-sanitize" DIFFUSION_FACILITATOR_SANITIZE=ON
source "$here/env.sh"
targets=()
for src in "$DF_SOURCE_DIR"/test/unit/*.cpp "$DF_SOURCE_DIR"/test/ros_unit/*.cpp; do
  name="$(basename "$src" .cpp)"
  [[ -n "$skip" && "$name" =~ $skip ]] && continue
  [[ "$name" =~ $pattern ]] && targets+=("diffusion_facilitator_$name")
done
[ ${#targets[@]} -gt 0 ] || { echo "[sanitize] no unit test matches '$pattern'" >&2; exit 2; }
"$here/build.sh" "${targets[@]}"
# Leaks are reported too; UB stops the test at the first finding (also compiled in: -fno-sanitize-recover).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$DF_SOURCE_DIR/test/sanitize/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
echo "[sanitize] running ${#targets[@]} unit tests under ASan + UBSan"
cd "$DF_BUILD_DIR"
names="$(printf '%s\n' "${targets[@]#diffusion_facilitator_}" | paste -sd'|')"
ctest --output-on-failure -j "${DF_TEST_JOBS:-2}" --timeout 2400 -R "_gtest_(${names})\$"
