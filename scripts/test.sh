#!/usr/bin/env bash
# Installs everything, builds, and runs every test (unit tests and rostests) with ctest.
# This is what .ci/run calls. Idempotent.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/install-deps.sh"
if [ -x "$here/install-models.sh" ]; then "$here/install-models.sh"; fi
"$here/build.sh"
source "$here/env.sh"
echo "[test] running all tests"
cd "$DF_BUILD_DIR"
ctest --output-on-failure -j "${DF_TEST_JOBS:-2}" --timeout 1200
