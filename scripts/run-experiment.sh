#!/usr/bin/env bash
# The main job, on an already built tree: draws the recorded sample keypoints as plotted observations.
# (Grows into simulate -> dataset -> train -> evaluate as those tools land.)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
run_dir="${DF_RUN_DIR:-$DF_SOURCE_DIR/runs/main}"
mkdir -p "$run_dir"
echo "[main] plotting the sample keypoints into $run_dir/plotted"
"$DF_BIN_DIR/plot_keypoints" --input "$DF_SOURCE_DIR/test/data/openpose_sample" --out "$run_dir/plotted"
