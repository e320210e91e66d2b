#!/usr/bin/env bash
# End to end, frame in to joint command out: replays a simulated session bag at 1x through replay.launch
# (JPEG frames on image_raw/compressed, pose_node, policy_node, retarget_node) and prints the sustained
# output rate, the share of frames acted on, the image -> joint_states latency (median, p95) and each
# stage's own time as the nodes report it (decode, pose, plot in pose_node; the decision in policy_node;
# retargeting in retarget_node).
#   scripts/benchmark-e2e.sh [CHECKPOINT|no_motion] [POSE]      (on a built tree)
#     CHECKPOINT  a trained checkpoint folder (default: runs/main/policy_keypoints if the main job ran,
#                 else no_motion)
#     POSE        movenet (the default backend) or posenet (both extract the poses from the frames), or
#                 recorded (the session's keypoints)
# Settings by environment: DF_E2E_SECONDS (30, length of the simulated session), DF_E2E_DIR (a work folder,
# default build/e2e; the session and bag are reused when present), DF_E2E_DECISIONS (worker or inline:
# where policy_node makes a chunked policy's decisions), DF_E2E_START_DELAY (5: seconds between launching and
# playing; with replay.launch's 2 s, frames of the first second can be lost while the nodes load their
# models and connect, which measures start-up, not the pipeline's rate).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
checkpoint="${1:-}"
pose="${2:-movenet}"
if [ -z "$checkpoint" ]; then
  checkpoint="$DF_SOURCE_DIR/runs/main/policy_keypoints"
  [ -f "$checkpoint/checkpoint.yaml" ] || checkpoint=no_motion
fi
case "$pose" in movenet | posenet | recorded) ;; *) echo "benchmark-e2e: POSE must be movenet, posenet or recorded, got '$pose'" >&2; exit 2 ;; esac
seconds="${DF_E2E_SECONDS:-30}"
decisions="${DF_E2E_DECISIONS:-worker}"
start_delay="${DF_E2E_START_DELAY:-5}"
work="${DF_E2E_DIR:-$DF_WS_DIR/e2e}"
mkdir -p "$work"
session="$work/session_${seconds}s"
bag="$work/session_${seconds}s.bag"
if [ ! -f "$session/session.yaml" ]; then
  "$DF_BIN_DIR/simulate_session" --out "$session" --set "duration_s=$seconds" --set seed=7 --overwrite >/dev/null
fi
[ -f "$bag" ] || "$DF_BIN_DIR/session_to_bag" "$session" "$bag" >/dev/null
log="$work/replay_$(basename "$checkpoint")_${pose}_$decisions.log"
pose_args=(pose_backend:="$pose")
if [ "$pose" = recorded ]; then pose_args+=("keypoints:=$session"); fi

echo "[e2e] $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); checkpoint $checkpoint, pose $pose, decisions $decisions, ${seconds} s bag"
"$DF_SOURCE_DIR/scripts/with-devel-env.sh" "$DF_WS_DIR" roslaunch diffusion_facilitator replay.launch \
  "bag:=$bag" "start_delay:=$start_delay" "checkpoint:=$checkpoint" "policy_decisions:=$decisions" measure_latency:=true "${pose_args[@]}" >"$log" 2>&1 &
launch_pid=$!
# The latency monitor prints its line once the bag has ended (and shuts itself down); then stop the rest.
deadline=$((SECONDS + seconds * 3 + 120))
until grep -q "latency image -> joint_states" "$log" || [ $SECONDS -ge $deadline ] || ! kill -0 $launch_pid 2>/dev/null; do
  sleep 1
done
kill -INT $launch_pid 2>/dev/null || true
wait $launch_pid 2>/dev/null || true

monitor="$(grep -a "latency image -> joint_states" "$log" | tail -1 || true)"
if [ -z "$monitor" ]; then
  echo "[e2e] no latency line in $log:"
  tail -20 "$log"
  exit 1
fi
/usr/bin/python3 - "$monitor" "$seconds" "$log" "$decisions" <<'EOF'
import re, sys
line, seconds, log, decisions = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
num = lambda pattern: float(re.search(pattern, line).group(1))
measured, median, p95 = num(r"(\d+) frames \(after"), num(r"median ([\d.]+) ms"), num(r"p95 ([\d.]+) ms")
missing = re.search(r"(\d+) of (\d+) frames gave no joint_states", line)
lost, played = (int(missing.group(1)), int(missing.group(2))) if missing else (0, None)
played = played or measured
acted = played - lost
print(f"frames played {played:.0f}, acted on {acted:.0f} ({100 * acted / played:.1f}%), "
      f"sustained output {acted / seconds:.1f} joint_states/s of {played / seconds:.1f} frames/s")
print(f"latency image -> joint_states: median {median:.1f} ms, p95 {p95:.1f} ms")
# The nodes' own reports (the last full period of each): what each stage costs per frame.
text = open(log, errors="replace").read()
pose = re.findall(r"pose_node: (\d+) frames, decode median ([\d.]+) ms \(p95 ([\d.]+)\), pose median ([\d.]+) ms "
                  r"\(p95 ([\d.]+)\), plot median ([\d.]+) ms over (\d+)", text)
policy = re.findall(r"policy_node: (\d+) predictions, latency median ([\d.]+) ms, p95 ([\d.]+) ms", text)
if pose:
    n, dec, dec95, est, est95, plot, plotted = pose[-1]
    plot_text = f"plot {plot} ms" if int(plotted) else "no plot (nobody subscribed)"
    print(f"pose_node per frame: decode {dec} ms (p95 {dec95}), pose {est} ms (p95 {est95}), {plot_text}")
retarget = re.findall(r"retarget_node: (\d+) actions, retarget median ([\d.]+) ms \(p95 ([\d.]+)\)", text)
decided = re.findall(r"policy_node: (\d+) decisions, median ([\d.]+) ms, p95 ([\d.]+) ms; chunks entered (\d+) frames "
                     r"late \(median, max (\d+)\); (\d+) frames waited", text)
if policy:
    n, med, p = policy[-1]
    print(f"policy_node per frame: {med} ms median (p95 {p}), from people in to action out")
if decided:
    n, med, p, lag, lag_max, waited = decided[-1]
    print(f"policy decisions ({decisions}): {med} ms median (p95 {p}); chunks entered {lag} frames late "
          f"(median, max {lag_max}); {waited} frames waited for a decision")
if retarget:
    n, med, p = retarget[-1]
    print(f"retarget_node per action: {med} ms median (p95 {p}), action in to joint targets out")
print(f"(log: {log})")
EOF
