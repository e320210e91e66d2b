#!/usr/bin/env bash
# Runs a command inside a catkin workspace's devel space: with-devel-env.sh WORKSPACE|DEVEL_DIR COMMAND [ARGS...]
# (the fault suite uses it; by hand: scripts/with-devel-env.sh build roslaunch ..., the same as sourcing
# build/devel/setup.bash first). The package's tools are on PATH by their bare names too.
set -eo pipefail
dir="$(cd "$1" && pwd)"; shift
to_run=("$@")
if [ -f "$dir/devel/setup.bash" ]; then devel="$dir/devel"; else devel="$dir"; fi
[ -f "$devel/setup.bash" ] || { echo "with-devel-env.sh: no setup.bash in $dir or $dir/devel (run scripts/build.sh)" >&2; exit 2; }
# catkin's setup.bash parses the positional parameters as its own options (a command's --help would be
# taken for one): it must see none.
set --
export PATH="/usr/bin:/bin:$PATH"
# shellcheck disable=SC1091
source "$devel/setup.bash"
export ROS_HOME="${ROS_HOME:-$(dirname "$devel")/ros_home}"
export PATH="$PATH:$devel/lib/diffusion_facilitator"
exec "${to_run[@]}"
