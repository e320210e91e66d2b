#!/usr/bin/env bash
# Screenshot of rviz showing the robot mid-gesture, under Xvfb (no display needed):
#   scripts/rviz-screenshot.sh OUT.png [BAG POSE_CONFIG]
# Without a bag it replays the rostests' generated session (a facilitator waving), looping, through
# replay.launch with rviz, waits until the robot's right arm is raised (right_shoulder_roll > 1.1 rad on
# joint_states) and grabs the virtual screen with ImageMagick's `import`. Uses its own master port and
# display, so it does not disturb a running ROS system. Needs a built package (scripts/build.sh).
set -euo pipefail
out="${1:?usage: rviz-screenshot.sh OUT.png [BAG POSE_CONFIG]}"
out="$(cd "$(dirname "$out")" && pwd)/$(basename "$out")"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/env.sh"
display_num="${DF_SCREENSHOT_DISPLAY:-97}"
port="${DF_SCREENSHOT_PORT:-11497}"
work="$(mktemp -d /tmp/df-rviz-XXXXXX)"
bag="${2:-}"
pose_config="${3:-}"
if [ -z "$bag" ]; then
  "$DF_BIN_DIR/make_pipeline_fixture" "$work/fixture" bag >/dev/null
  bag="$work/fixture/session.bag"
  pose_config="$work/fixture/pose.yaml"
  # loop the recording: keypoints wrap around with the bag
  printf '    loop: true\n' >> "$pose_config"
fi

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  sleep 2
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

Xvfb ":$display_num" -screen 0 1280x800x24 -nolisten tcp >"$work/xvfb.log" 2>&1 &
pids+=($!)
export DISPLAY=":$display_num" LIBGL_ALWAYS_SOFTWARE=1
export ROS_MASTER_URI="http://localhost:$port"
sleep 1
"$here/with-devel-env.sh" "$DF_BUILD_DIR" roslaunch -p "$port" diffusion_facilitator replay.launch \
  bag:="$bag" pose_config:="$pose_config" loop:=true rviz:=true >"$work/launch.log" 2>&1 &
pids+=($!)

# rviz with software OpenGL takes a while; then wait for the raised arm (index 7: right_shoulder_roll, the
# joints are sorted by name).
sleep "${DF_SCREENSHOT_WARMUP:-15}"
"$here/with-devel-env.sh" "$DF_BUILD_DIR" timeout 30 rostopic echo -n 1 --filter \
  "m.name[7] == 'right_shoulder_roll' and m.position[7] > 1.1" /joint_states >/dev/null
import -window root "$out"
echo "rviz-screenshot: wrote $out"
