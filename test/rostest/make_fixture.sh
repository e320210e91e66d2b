#!/usr/bin/env bash
# Runs make_pipeline_fixture from the devel or install space (catkin_find, as rosrun finds it; the .test
# files cannot rosrun inside a param command). make_fixture.sh FOLDER bag|folder|people|robot
set -euo pipefail
for dir in $(catkin_find --libexec diffusion_facilitator); do
  if [ -x "$dir/make_pipeline_fixture" ]; then exec "$dir/make_pipeline_fixture" "$@"; fi
done
echo "make_fixture.sh: make_pipeline_fixture is not built (run scripts/build.sh)" >&2
exit 1
