#!/usr/bin/env bash
# Installs everything, builds, and runs the package's main job on its built-in default.
# Idempotent; prints what it does. Output goes to ${DF_RUN_DIR:-runs/main}.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/install-deps.sh"
if [ -x "$here/install-models.sh" ]; then "$here/install-models.sh"; fi
"$here/build.sh"
source "$here/env.sh"
exec "$here/run-experiment.sh" "$@"
