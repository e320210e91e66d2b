#!/usr/bin/env bash
# The per-frame stages before the policy, timed by their Google Benchmarks on this machine, as one CSV for
# the experiment's Table III (time from the raw frame to the action, per conditioning):
#   decode  one 1920x960 JPEG decoded whole (pose_benchmark BM_DecodeJpeg/reduce:1)
#   pose    MoveNet on the whole frame, the latency of a frame that runs the network (BM_PoseFrame, every:1)
#   pose_mean  the configured default, the network on every 2nd frame and optical flow between (every:0)
#   plot    drawing everyone's keypoints as the 64x64 plotted observation (pose_plot_benchmark)
#   resize  the raw frame resized to the 64x64 observation (pose_plot_benchmark)
# Columns: stage,median_ms,p95_ms,note; median and p95 over the repetitions (each the mean of many runs).
#   scripts/benchmark-stages.sh OUT.csv [REPETITIONS]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
out="$1"
repetitions="${2:-3}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$DF_BIN_DIR/pose_benchmark" \
  --benchmark_filter='BM_DecodeJpeg/reduce:1/|BM_PoseFrame/posenet:0/width:0/height:0/threads:0/every:[01]/' \
  --benchmark_repetitions="$repetitions" --benchmark_out="$work/pose.json" --benchmark_out_format=json > /dev/null
"$DF_BIN_DIR/pose_plot_benchmark" --benchmark_filter='BM_MakeObservation64' --benchmark_repetitions="$repetitions" \
  --benchmark_out="$work/plot.json" --benchmark_out_format=json > /dev/null
/usr/bin/python3 - "$work/pose.json" "$work/plot.json" "$out" <<'PY'
import csv, json, os, sys

# Stage name -> the benchmark run name it is read from, and what it measures.
STAGES = [
    ("decode", "BM_DecodeJpeg/reduce:1", "pose_benchmark: one 1920x960 JPEG decoded whole"),
    ("pose", "BM_PoseFrame/posenet:0/width:0/height:0/threads:0/every:1",
     "pose_benchmark: MoveNet 480x128 on the whole frame, 2 threads (a frame that runs the network)"),
    ("pose_mean", "BM_PoseFrame/posenet:0/width:0/height:0/threads:0/every:0",
     "pose_benchmark: the default, MoveNet on every 2nd frame and optical flow between (mean per frame)"),
    ("plot", "BM_MakeObservation64/plotted:1", "pose_plot_benchmark: six people drawn as the 64x64 observation"),
    ("resize", "BM_MakeObservation64/plotted:0",
     "pose_plot_benchmark: the 1920x960 frame resized to the 64x64 observation (area averaging)"),
]
SCALE = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}

runs = {}
for path in sys.argv[1:3]:
    for b in json.load(open(path))["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        name = b["run_name"].split("/min_time")[0].replace("/real_time", "")
        runs.setdefault(name, []).append(b["real_time"] * SCALE[b["time_unit"]])

def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]

tmp = sys.argv[3] + ".tmp"
with open(tmp, "w", newline="") as f:
    out = csv.writer(f, lineterminator="\n")  # the notes hold commas: quoted
    out.writerow(["stage", "median_ms", "p95_ms", "note"])
    for stage, name, note in STAGES:
        if name not in runs:
            print(f"benchmark-stages: {name} did not run (models missing?); {stage} left out", file=sys.stderr)
            continue
        times = runs[name]
        out.writerow([stage, f"{percentile(times, 0.5):.3f}", f"{percentile(times, 0.95):.3f}",
                      f"{note} ({len(times)} repetitions)"])
os.replace(tmp, sys.argv[3])
PY
cat "$out"
