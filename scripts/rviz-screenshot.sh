#!/usr/bin/env bash
# Screenshot of rviz showing the robot mid-gesture, under Xvfb (no display needed):
#   scripts/rviz-screenshot.sh OUT.png [BAG POSE_CONFIG]
# Without a bag it replays the rostests' simulated session (8 s, music teacher style) through
# replay.launch with rviz; the bag starts once rviz has had time to come up (DF_SCREENSHOT_WARMUP seconds,
# 15), then the script waits until the robot's right arm is raised (right_shoulder_roll above
# DF_SCREENSHOT_MIN_ROLL rad, 0.45, on joint_states) and grabs the virtual screen with ImageMagick's `import`. The bag is not looped: a loop
# sends the simulated clock back, and rviz then drops its transforms for a moment. Uses its own master port and
# display, so it does not disturb a running ROS system. Needs a built package (scripts/build.sh).
# DF_SCREENSHOT_JOINT / DF_SCREENSHOT_MIN_ROLL / DF_SCREENSHOT_WAIT: which joint must pass which position (rad)
# within how many seconds of the bag's start.
# DF_SCREENSHOT_ARGS: more replay.launch arguments, e.g. the closed loop of a robot-seat session's bag:
#   DF_SCREENSHOT_ARGS="pose_input:=people checkpoint:=runs/main/policy_keypoints facilitator_source:=generated" \
#     scripts/rviz-screenshot.sh docs/images/rviz-closed-loop.png ROBOT_SESSION.bag ""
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
fi
warmup="${DF_SCREENSHOT_WARMUP:-15}"

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  sleep 2
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
  cp "$work/launch.log" /tmp/df-rviz-screenshot-launch.log 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

Xvfb ":$display_num" -screen 0 1280x800x24 -nolisten tcp >"$work/xvfb.log" 2>&1 &
pids+=($!)
export DISPLAY=":$display_num" LIBGL_ALWAYS_SOFTWARE=1
export ROS_MASTER_URI="http://localhost:$port"
sleep 1
"$here/with-devel-env.sh" "$DF_WS_DIR" roslaunch -p "$port" diffusion_facilitator replay.launch \
  bag:="$bag" pose_config:="$pose_config" start_delay:="$warmup" rviz:=true ${DF_SCREENSHOT_ARGS:-} >"$work/launch.log" 2>&1 &
pids+=($!)

echo "rviz-screenshot: waiting for the master at $(date +%T)" >&2
for _ in $(seq 60); do
  "$here/with-devel-env.sh" "$DF_WS_DIR" rostopic list >/dev/null 2>&1 && break
  sleep 0.5
done
# Wait for the raised arm: the position of DF_SCREENSHOT_JOINT (right_shoulder_roll) above DF_SCREENSHOT_MIN_ROLL
# on joint_states. `rostopic echo -p` gives %time, seq, stamp, frame_id, then the 8 names, then the 8 positions.
joint="${DF_SCREENSHOT_JOINT:-right_shoulder_roll}"
if ! ( "$here/with-devel-env.sh" "$DF_WS_DIR" timeout "$((warmup + ${DF_SCREENSHOT_WAIT:-30}))" rostopic echo -p /joint_states 2>/dev/null || true ) |
    awk -F, -v min="${DF_SCREENSHOT_MIN_ROLL:-0.45}" -v joint="$joint" \
      'NR > 1 { for (i = 5; i <= 12; ++i) if ($i == joint && $(i + 8) + 0 > min + 0) { found = 1; exit } } END { exit !found }'; then
  echo "rviz-screenshot: $joint never rose above ${DF_SCREENSHOT_MIN_ROLL:-0.45} rad; see $work/launch.log" >&2
  exit 1
fi
echo "rviz-screenshot: arm raised at $(date +%T)" >&2
sleep 0.3  # let rviz (software OpenGL) draw that pose
import -window root "$out"
echo "rviz-screenshot: wrote $out"
