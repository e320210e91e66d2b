#!/usr/bin/env bash
# The fault-injection suite: the built tools and nodes against bad configuration, corrupt and absurd files,
# outputs that must not be replaced, a full disk, kill -9 at random points, and a burst of actions to
# retarget_node. Every case says what must happen (a clean, typed error naming the problem; a warning; or
# success) and what must survive it (files verified by hash). Prints one summary line:
#   fault injection: N cases tried, P passed, nothing lost (F outputs verified intact by hash)
# and exits non-zero if any case failed.
#   fault_injection.sh DEVEL_DIR [JUNIT_RESULTS]   (with the devel space's environment: run_tests and ctest
#   run it so, through catkin's env.sh; by hand: scripts/with-devel-env.sh build test/fault/fault_injection.sh build/devel)
# DF_FAULT_SEED picks the random kill points (default: a fixed seed, so CI runs are reproducible);
# DF_FAULT_GROUPS="outputs settings" runs some groups only; DF_FAULT_KEEP=1 keeps the work folder and logs.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
devel_dir="$(cd "${1:?usage: fault_injection.sh DEVEL_DIR [JUNIT_RESULTS]}" && pwd)"
junit_results="${2:-}"
bin="$devel_dir/lib/diffusion_facilitator"
fault_seed="${DF_FAULT_SEED:-15}"
work="$(mktemp -d "${TMPDIR:-/tmp}/df_fault.XXXXXX")"
export OMP_NUM_THREADS=1
source "$here/lib.sh"
cleanup() {
  release_full_disk
  if [ "${DF_FAULT_KEEP:-0}" = 1 ]; then echo "[fault] kept $work (logs in $log_dir)"; else rm -rf "$work"; fi
}
trap cleanup EXIT

# --- fixtures: what a user has on disk before things go wrong ----------------------------------------
# A rendered 12 s session (frames, keypoints, ground truth), its keypoints and raw datasets, a tiny trained
# checkpoint, a bag, and a robot session for the closed loop.
echo "[fault] fixtures in $work (seed $fault_seed)"
tiny_model=(--set model.embed_dim=32 --set model.token_dim=16 --set model.blocks=1 --set model.heads=2
            --set model.attention_dim=32 --set model.feedforward_dim=32 --set training.threads=1
            --set training.batch_size=16 --set training.max_steps_per_epoch=4 --set training.progress_interval_s=1000)
session="$work/session"
dataset="$work/keypoints.h5"
raw_dataset="$work/raw.h5"
checkpoint="$work/checkpoint"
bag="$work/session.bag"
robot_session="$work/robot_session"
small_sets=(--set dataset.block_frames=60 --set dataset.horizon=8 --set dataset.execute_steps=4)
fixture() {
  "$@" >"$log_dir/fixture.out" 2>"$log_dir/fixture.err" </dev/null || {
    echo "[fault] fixture step failed: $*"
    cat "$log_dir/fixture.err"
    exit 1
  }
}
fixture "$bin/simulate_session" --out "$session" --set duration_s=12 --set seed=3
fixture "$bin/build_dataset" --session "$session" --output "$dataset" "${small_sets[@]}"
fixture "$bin/build_dataset" --session "$session" --output "$raw_dataset" "${small_sets[@]}" --set dataset.conditioning=raw
fixture "$bin/train_policy" --dataset "$dataset" --checkpoint "$checkpoint" --epochs 2 "${tiny_model[@]}"
fixture "$bin/session_to_bag" "$session" "$bag"
fixture "$bin/simulate_session" --out "$robot_session" --set duration_s=4 --set seed=3 --set facilitator=robot --keypoints-only
for path in "$session" "$dataset" "$raw_dataset" "$checkpoint" "$bag" "$robot_session"; do remember "$path"; done

# --- the cases -----------------------------------------------------------------------------------------
for group in ${DF_FAULT_GROUPS:-outputs corrupt_inputs settings full_disk kills ros}; do
  echo "[fault] $group"
  source "$here/cases_$group.sh"
done

# What every case must have left alone, checked once more at the end.
echo "[fault] the fixtures after every case"
for path in "$session" "$dataset" "$raw_dataset" "$bag" "$robot_session"; do
  expect_intact "end_intact_$(basename "$path")" "$path"
done

echo
if [ "${#failed_cases[@]}" -eq 0 ]; then
  summary="fault injection: $tried cases tried, $passed passed, nothing lost ($verified_files outputs verified intact by hash)"
  status=0
else
  summary="fault injection: $tried cases tried, $passed passed, ${#failed_cases[@]} FAILED: ${failed_cases[*]}"
  status=1
fi
echo "$summary"
if [ -n "$junit_results" ]; then
  echo "$summary" >"$log_dir/summary.txt"
  "$source_dir/scripts/write-junit.sh" "$junit_results" fault_injection "$status" "$log_dir/summary.txt"
fi
exit $status
