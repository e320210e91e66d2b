#!/usr/bin/env bash
# What running capture_node and pose_node as nodelets in one process saves on the live path (robot.launch):
# plays the e2e session's 1920x960 frames (an image folder, as a camera would deliver them) through
# robot.launch twice, nodelets:=true and nodelets:=false, and prints per frame the CPU time of the capture and
# pose processes together (from /proc, user + system) and pose_node's own stage times.
#   scripts/benchmark-nodelets.sh [SECONDS]     (on a built tree; after scripts/benchmark-e2e.sh made the
#                                                session, or it makes one)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
seconds="${1:-30}"
work="${DF_E2E_DIR:-$DF_WS_DIR/e2e}"
frames="$work/session_${seconds}s/frames"
if [ ! -d "$frames" ]; then
  "$DF_BIN_DIR/simulate_session" --out "$work/session_${seconds}s" --set "duration_s=$seconds" --set seed=7 \
    --overwrite >/dev/null
fi
ticks="$(getconf CLK_TCK)"
cpu_of() {  # pids -> user+system seconds
  local total=0
  for pid in "$@"; do
    read -r -a f <"/proc/$pid/stat" || continue
    total=$((total + f[13] + f[14]))
  done
  awk -v t="$total" -v k="$ticks" 'BEGIN { printf "%.2f", t / k }'
}
echo "[nodelets] $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); $seconds s of frames from $frames"
for nodelets in true false; do
  log="$work/robot_nodelets_$nodelets.log"
  # Line-buffered: the nodes' lines reach the log as they are printed (the loop below waits for one).
  ROSCONSOLE_STDOUT_LINE_BUFFERED=1 PYTHONUNBUFFERED=1 "$DF_SOURCE_DIR/scripts/with-devel-env.sh" "$DF_WS_DIR" roslaunch diffusion_facilitator robot.launch \
    "device:=$frames" simulated_robot:=true "nodelets:=$nodelets" >"$log" 2>&1 &
  launch_pid=$!
  until grep -q "capture_node: end of" "$log" 2>/dev/null || ! kill -0 $launch_pid 2>/dev/null; do
    # The perception processes: the manager (nodelets) or capture_node and pose_node.
    pids=($(pgrep -f "__name:=(perception_manager|capture_node|pose_node)" | while read -r p; do
      tr '\0' ' ' <"/proc/$p/cmdline" 2>/dev/null | grep -q "nodelet load" || echo "$p"; done || true))
    [ ${#pids[@]} -gt 0 ] && last_cpu="$(cpu_of "${pids[@]}")"
    sleep 1
  done
  sleep 1
  kill -INT $launch_pid 2>/dev/null || true
  wait $launch_pid 2>/dev/null || true
  published="$(grep -ao "after [0-9]* frames" "$log" | tail -1 | grep -o "[0-9]*" || echo 0)"
  report="$(grep -a "pose_node: [0-9]* frames, decode" "$log" | tail -2 | head -1 | sed 's/.*pose_node: //; s/\x1b\[0m//g')"
  posed="$(grep -ao "pose_node: [0-9]* frames, decode" "$log" | awk '{ n += $2 } END { print n + 0 }')"
  echo "nodelets:=$nodelets: $published frames captured, $posed through pose_node; capture + pose CPU ${last_cpu:-?} s," \
    "$(awk -v c="${last_cpu:-0}" -v n="$published" 'BEGIN { ms = 0; if (n > 0) ms = 1000 * c / n; printf "%.1f", ms }') ms per frame;" \
    "pose_node: $report"
done
