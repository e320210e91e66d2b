# A full disk and a read-only file system under each tool that writes: a clean error that says so (not "disk
# full?" on a read-only disk), the previous output bit-identical, no temporary left, and the next run (with
# space) succeeds. The disk is a small tmpfs where this machine lets the suite mount one; elsewhere a
# file-size limit (ulimit -f: EFBIG instead of ENOSPC) stands in for it and the read-only cases are skipped
# with a line saying so. Sourced by fault_injection.sh.

make_full_disk 96m
disk="$full_disk_dir"

# Leaves about KIB KiB free on the tmpfs (a filler file takes the rest).
leave_free() {
  rm -f "$disk/filler"
  local avail
  avail="$(df --output=avail -k "$disk" | tail -1 | tr -d ' ')"
  if [ "$avail" -gt "$1" ]; then fallocate -l "$(( (avail - $1) * 1024 ))" "$disk/filler" 2>/dev/null ||
    dd if=/dev/zero of="$disk/filler" bs=1k count="$((avail - $1))" status=none 2>/dev/null || true; fi
}

# full_disk_case NAME PREVIOUS COMMAND...: PREVIOUS (a file or folder on the small disk, replaced with
# --overwrite or --resume by COMMAND) survives a write that runs out of space.
full_disk_case() {
  local name="$1" previous="$2"
  shift 2
  remember "$previous"
  if [ -n "$disk" ]; then
    leave_free 64
    expect_error "$name" "disk full|no space" "$@"
  else
    expect_error "$name" "too large|disk full|no space" run_with_file_limit 64 "$@"
  fi
  expect_intact "${name}_previous_intact" "$previous"
  expect_no_temporaries "${name}_no_temporaries" "$(dirname "$previous")"
  if [ -n "$disk" ]; then rm -f "$disk/filler"; fi
}

root="${disk:-$work/limited}"
mkdir -p "$root"
if [ -z "$disk" ]; then echo "note  no tmpfs here (not root, or no mount permission): the full-disk cases use ulimit -f"; fi

cp "$raw_dataset" "$root/raw.h5"
full_disk_case disk_full_build_dataset "$root/raw.h5" \
  "$bin/build_dataset" --session "$session" --output "$root/raw.h5" "${small_sets[@]}" --set dataset.conditioning=raw --overwrite

# A keypoints dataset fails in its final flush (HDF5's metadata), a path the raw one does not reach.
cp "$dataset" "$root/keypoints.h5"
full_disk_case disk_full_build_keypoints_dataset "$root/keypoints.h5" \
  "$bin/build_dataset" --session "$session" --output "$root/keypoints.h5" "${small_sets[@]}" --overwrite

rm -rf "$root/ck" && cp -r "$checkpoint" "$root/ck"
full_disk_case disk_full_train_save "$root/ck" "$bin/train_policy" --dataset "$dataset" --checkpoint "$root/ck" --resume --epochs 3 "${tiny_model[@]}"
expect_true disk_full_train_checkpoint_consistent "the checkpoint's files do not match its manifest" checkpoint_consistent "$root/ck"
expect_success disk_full_train_resumes_after "$bin/train_policy" --dataset "$dataset" --checkpoint "$root/ck" --resume --epochs 3 "${tiny_model[@]}"
expect_true disk_full_train_resumed_consistent "the resumed checkpoint's files do not match its manifest" checkpoint_consistent "$root/ck"

cp "$bag" "$root/session.bag"
full_disk_case disk_full_session_to_bag "$root/session.bag" "$bin/session_to_bag" "$session" "$root/session.bag" --overwrite

rm -rf "$root/sim" && cp -r "$robot_session" "$root/sim"
full_disk_case disk_full_simulate "$root/sim" "$bin/simulate_session" --out "$root/sim" --set duration_s=30 --overwrite

mkdir -p "$root/eval"
echo "previous results" >"$root/eval/r.csv"; echo "previous" >"$root/eval/r.md"; echo "previous" >"$root/eval/r_samples.csv"
if [ -n "$disk" ]; then
  remember "$root/eval"
  leave_free 0
  expect_error disk_full_evaluate "disk full|no space" "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" \
    --output "$root/eval/r" --overwrite --set evaluation.max_samples=4 --set evaluation.samples=2 --set evaluation.bootstrap_resamples=20
  expect_intact disk_full_evaluate_previous_intact "$root/eval"
  expect_no_temporaries disk_full_evaluate_no_temporaries "$root/eval"
  rm -f "$disk/filler"
fi

# Read-only: the same writes, refused with the right reason.
if [ -n "$disk" ] && mount -o remount,ro "$disk" 2>/dev/null; then
  expect_error read_only_build_dataset "read-only" \
    "$bin/build_dataset" --session "$session" --output "$root/raw.h5" "${small_sets[@]}" --set dataset.conditioning=raw --overwrite
  expect_error read_only_train_save "read-only" "$bin/train_policy" --dataset "$dataset" --checkpoint "$root/ck" --resume --epochs 4 "${tiny_model[@]}"
  expect_error read_only_session_to_bag "read-only" "$bin/session_to_bag" "$session" "$root/session.bag" --overwrite
  expect_error read_only_simulate "read-only" "$bin/simulate_session" --out "$root/sim" --set duration_s=2 --overwrite
  expect_error read_only_evaluate "read-only" "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" \
    --output "$root/eval/r" --overwrite --set evaluation.max_samples=4 --set evaluation.samples=2
  for name in read_only_build_dataset read_only_train_save read_only_session_to_bag read_only_simulate read_only_evaluate; do
    expect_true "${name}_not_disk_full" "a read-only file system reported as a full disk" \
      bash -c "! grep -qi 'disk full' '$log_dir/$name.err'"
  done
  mount -o remount,rw "$disk" 2>/dev/null || true
else
  echo "skip  read-only cases: no remountable tmpfs on this machine"
fi
release_full_disk
full_disk_dir=""
