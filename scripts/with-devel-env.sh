#!/usr/bin/env bash
# Runs a command inside the package's devel space: with-devel-env.sh BUILD_DIR COMMAND [ARGS...]
# (ctest uses it for rostests; it is also handy by hand: scripts/with-devel-env.sh build roslaunch ...).
set -eo pipefail
build_dir="$(cd "$1" && pwd)"; shift
export PATH="/usr/bin:/bin:$PATH"
# shellcheck disable=SC1091
source "$build_dir/devel/setup.bash"
source_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# rospack finds the package by its package.xml in the source folder, whatever the folder is called.
export ROS_PACKAGE_PATH="$source_dir:${ROS_PACKAGE_PATH:-/usr/share}"
export ROS_HOME="${ROS_HOME:-$build_dir/ros_home}"
exec "$@"
