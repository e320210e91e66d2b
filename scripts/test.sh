#!/usr/bin/env bash
# Installs everything, builds the package and its tests in the catkin workspace, and runs every test (unit
# tests, rostests, the fault-injection suite, catkin_lint) with ctest in the build space. This is what
# .ci/run calls. Idempotent. (`catkin_make -C build run_tests` runs the same tests, one after another.)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/install-deps.sh"
if [ -x "$here/install-models.sh" ]; then "$here/install-models.sh"; fi
"$here/build.sh" all tests
source "$here/env.sh"
echo "[test] running all tests"
cd "$DF_BUILD_DIR"
ctest --output-on-failure -j "${DF_TEST_JOBS:-2}" --timeout 1200
