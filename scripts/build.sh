#!/usr/bin/env bash
# Configures and builds the package in build/ (catkin devel space in build/devel).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
jobs="${DF_JOBS:-$(nproc)}"
echo "[build] configuring in $DF_BUILD_DIR"
cmake -S "$DF_SOURCE_DIR" -B "$DF_BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$DF_BUILD_DIR.configure.log" 2>&1 \
  || { cat "$DF_BUILD_DIR.configure.log"; exit 1; }
echo "[build] compiling with $jobs jobs"
cmake --build "$DF_BUILD_DIR" -j "$jobs"
