#!/usr/bin/env bash
# Runs a command inside the package's devel space: with-devel-env.sh BUILD_DIR COMMAND [ARGS...]
# (ctest uses it for rostests; it is also handy by hand: scripts/with-devel-env.sh build roslaunch ..., or
# scripts/with-devel-env.sh build train_policy --help).
set -eo pipefail
build_dir="$(cd "$1" && pwd)"; shift
to_run=("$@")
# catkin's setup.bash parses the positional parameters as its own options (a command's --help would be
# taken for one): it must see none.
set --
export PATH="/usr/bin:/bin:$PATH"
# shellcheck disable=SC1091
source "$build_dir/devel/setup.bash"
source_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# rospack finds the package by its package.xml in the source folder, whatever the folder is called.
export ROS_PACKAGE_PATH="$source_dir:${ROS_PACKAGE_PATH:-/usr/share}"
export ROS_HOME="${ROS_HOME:-$build_dir/ros_home}"
# The package's tools and nodes by their bare names (with-devel-env.sh build train_policy --help).
export PATH="$PATH:$build_dir/devel/lib/diffusion_facilitator"
exec "${to_run[@]}"
