#!/usr/bin/env bash
# Runs make_pipeline_fixture from the devel space (rosrun skips executables under the package's own
# build/ folder, where scripts/build.sh puts them). Used by the .test files: make_fixture.sh FOLDER bag|folder
set -euo pipefail
for dir in $(catkin_find --libexec diffusion_facilitator); do
  if [ -x "$dir/make_pipeline_fixture" ]; then exec "$dir/make_pipeline_fixture" "$@"; fi
done
echo "make_fixture.sh: make_pipeline_fixture is not built (run scripts/build.sh)" >&2
exit 1
