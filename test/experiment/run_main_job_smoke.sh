#!/usr/bin/env bash
# ctest `experiment_main_job_smoke`: the README's main job (scripts/run-experiment.sh) end to end at the tiny
# size of tiny_pipeline.yaml, in a fresh folder: it must finish, write the report with its tables and
# figures and each style's validation session, skip every finished step when run again, and recompute only
# what was deleted. Usage: run_main_job_smoke.sh DEVEL_PREFIX [RESULTS_FILE]
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
devel="$1" results="${2:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
source "$source_dir/test/script_checks.sh" "[main job]"
run_job() {  # run_job OUTPUT_LOG: the main job on the tiny configuration into $work/run
  DF_WS_DIR="$(dirname "$devel")" DF_PIPELINE_CONFIG="$here/tiny_pipeline.yaml" DF_RUN_DIR="$work/run" \
    bash "$source_dir/scripts/run-experiment.sh" >"$1" 2>&1
}
# The steps the runner logs when it computes something (not when it skips it).
steps='^\[main\] (simulating|building|training|evaluating|closed loop|mode coverage|timing)'
has() { grep -q -- "$2" "$1"; }
lacks() { ! grep -Eq -- "$2" "$1"; }

check "the tiny main job finishes" run_job "$work/first.log"
report="$work/run/report.md"
for section in "## Table I analogue" "## Table II analogue" "## Table III analogue" "## Mode coverage at invitations" \
               "## Contingency: head toward the new speaker" "styles/teacher/session_validation" "| served epoch |"; do
  check "report.md has \"$section\"" has "$report" "$section"
done
for figure in fig3_time_vs_mpjpe.png error_vs_horizon.png motion_strip.png; do
  check "figures/$figure is written" test -s "$work/run/figures/$figure"
done
check "the probe read the validation session" has "$work/run/styles/teacher/policy_keypoints/checkpoint.yaml" \
  "session: session_validation"
check "run again, it finishes" run_job "$work/again.log"
check "run again, every step is skipped" lacks "$work/again.log" "$steps"
rm -f "$work/run/styles/teacher/eval_samples.csv"
check "with one output deleted, it finishes" run_job "$work/partial.log"
check "with one output deleted, that step runs" has "$work/partial.log" "-> $work/run/styles/teacher/eval\.\*"
check "with one output deleted, nothing else runs" test "$(grep -Ec "$steps" "$work/partial.log")" -eq 1
if [ "$failures" -gt 0 ]; then  # the job's own logs, for the junit result
  for f in first again partial; do [ -f "$work/$f.log" ] && { echo "--- $f.log (tail)"; tail -n 30 "$work/$f.log"; } >>"$checks_log"; done
fi
checks_finish main_job_smoke "$results"
