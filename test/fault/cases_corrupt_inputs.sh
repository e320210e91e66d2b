# Corrupt, truncated and absurd inputs: OpenPose JSON, JPEG frames, session metadata, HDF5 datasets and
# checkpoints. Each is a clean error naming the file, or (an absurd keypoint) a warning with the point
# dropped; never a crash, a NaN reported as a result, or a silently wrong number. Sourced by fault_injection.sh.

bad="$work/corrupt"
mkdir -p "$bad"
# A copy of the session (keypoints only, 3 s) to damage one file at a time.
fresh_session() {
  rm -rf "$bad/s"
  "$bin/simulate_session" --out "$bad/s" --set duration_s=3 --set seed=5 >/dev/null 2>&1 </dev/null
}
first_json() { find "$1/keypoints" -name '*.json' | LC_ALL=C sort | sed -n 20p; }

# OpenPose JSON
fresh_session
json="$(first_json "$bad/s")"
/usr/bin/python3 - "$json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
d["people"][0]["pose_keypoints_2d"][3] = 1e300   # the neck's x
json.dump(d, open(sys.argv[1], "w"))
EOF
expect_warning json_absurd_keypoint_stats "warning" "$bin/session_stats" "$bad/s"
expect_true json_absurd_keypoint_stats_finite "session_stats printed a non-finite or absurd number" \
  bash -c "! grep -Eiq 'nan|inf|e\+[0-9]{2,}' '$log_dir/json_absurd_keypoint_stats.out'"
expect_warning json_absurd_keypoint_dataset "warning" \
  "$bin/build_dataset" --session "$bad/s" --output "$bad/absurd.h5" --set dataset.block_frames=30
expect_success json_absurd_keypoint_trains "$bin/train_policy" --dataset "$bad/absurd.h5" --checkpoint "$bad/absurd_ckpt" \
  --epochs 1 "${tiny_model[@]}"

fresh_session
json="$(first_json "$bad/s")"
truncate_copy "$json" "$json.cut" 50 && mv "$json.cut" "$json"
expect_error json_truncated "$(basename "$json")" "$bin/session_stats" "$bad/s"
echo "garbage, not JSON {" >"$json"
expect_error json_garbage "$(basename "$json")" "$bin/build_dataset" --session "$bad/s" --output "$bad/g.h5"
echo '{"version": 1.3, "people": [{"pose_keypoints_2d": [NaN, 1, 0.9]}]}' >"$json"
expect_error json_nan_literal "$(basename "$json")" "$bin/session_stats" "$bad/s"
echo '{"version": 1.3, "people": [{"pose_keypoints_2d": [1, 2]}]}' >"$json"
expect_error json_wrong_length "$(basename "$json")" "$bin/session_stats" "$bad/s"
: >"$json"
expect_error json_empty "$(basename "$json")" "$bin/session_stats" "$bad/s"
expect_no_temporaries json_failures_leave_no_temporaries "$bad"

# JPEG frames (the rendered session: raw conditioning and the bag read the pixels)
rm -rf "$bad/r" && cp -r "$session" "$bad/r"
frame="$(find "$bad/r/frames" -name '*.jpg' | LC_ALL=C sort | sed -n 40p)"
truncate_copy "$frame" "$frame.cut" 60 && mv "$frame.cut" "$frame"
expect_error jpeg_truncated_dataset "$(basename "$frame")|truncated" \
  "$bin/build_dataset" --session "$bad/r" --output "$bad/r.h5" "${small_sets[@]}" --set dataset.conditioning=raw
expect_error jpeg_truncated_bag "$(basename "$frame")|truncated" "$bin/session_to_bag" "$bad/r" "$bad/r.bag"
expect_true jpeg_truncated_bag_nothing_left "a partial bag or its temporary was left" \
  bash -c "[ ! -e '$bad/r.bag' ] && [ -z \"\$(ls '$bad' | grep -E 'r\\.bag.*(tmp|active)')\" ]"
: >"$frame"
expect_error jpeg_empty_dataset "$(basename "$frame")|empty" \
  "$bin/build_dataset" --session "$bad/r" --output "$bad/r.h5" "${small_sets[@]}" --set dataset.conditioning=raw
expect_error jpeg_empty_bag "$(basename "$frame")|empty" "$bin/session_to_bag" "$bad/r" "$bad/r.bag"
rm -f "$frame"
expect_error jpeg_missing_dataset "$(basename "$frame")|missing|frame" \
  "$bin/build_dataset" --session "$bad/r" --output "$bad/r.h5" "${small_sets[@]}" --set dataset.conditioning=raw

# session.yaml
fresh_session
cp "$bad/s/session.yaml" "$bad/session.yaml.good"
grep -v '^fps:' "$bad/session.yaml.good" >"$bad/s/session.yaml"
expect_error session_yaml_no_fps "fps" "$bin/session_stats" "$bad/s"
grep -v '^image_width:' "$bad/session.yaml.good" >"$bad/s/session.yaml"
expect_error session_yaml_no_width "image_width" "$bin/build_dataset" --session "$bad/s" --output "$bad/w.h5"
sed 's/^fps:.*/fps: .nan/' "$bad/session.yaml.good" >"$bad/s/session.yaml"
expect_error session_yaml_nan_fps "fps" "$bin/session_stats" "$bad/s"
echo "{ not: yaml: at all" >"$bad/s/session.yaml"
expect_error session_yaml_garbage "session.yaml" "$bin/session_stats" "$bad/s"
expect_error session_missing "session|exist|not found" "$bin/session_stats" "$bad/no_such_session"

# HDF5 datasets
truncate_copy "$dataset" "$bad/truncated.h5" 50
expect_error dataset_truncated "truncated.h5" "$bin/train_policy" --dataset "$bad/truncated.h5" --checkpoint "$bad/c1" --epochs 1 "${tiny_model[@]}"
flip_bytes "$dataset" "$bad/flipped.h5" 12
expect_error dataset_flipped_bytes "flipped.h5" "$bin/train_policy" --dataset "$bad/flipped.h5" --checkpoint "$bad/c2" --epochs 1 "${tiny_model[@]}"
flip_bytes "$raw_dataset" "$bad/flipped_raw.h5" 12
expect_error dataset_raw_flipped_bytes "flipped_raw.h5" \
  "$bin/train_policy" --dataset "$bad/flipped_raw.h5" --checkpoint "$bad/c3" --epochs 1 "${tiny_model[@]}"
: >"$bad/empty.h5"
expect_error dataset_empty "empty.h5" "$bin/evaluate_policy" --dataset "$bad/empty.h5" --checkpoint "$checkpoint" --output "$bad/e1"
cp "$session/session.yaml" "$bad/not_hdf5.h5"
expect_error dataset_not_hdf5 "not_hdf5.h5|HDF5" "$bin/train_policy" --dataset "$bad/not_hdf5.h5" --checkpoint "$bad/c4" --epochs 1
expect_true dataset_failures_make_no_checkpoint "a failed start left a checkpoint folder" \
  bash -c "[ ! -e '$bad/c1/checkpoint.yaml' ] && [ ! -e '$bad/c2/checkpoint.yaml' ] && [ ! -e '$bad/c4/checkpoint.yaml' ]"

# Checkpoints (a copy each, damaged one way)
damaged() {
  rm -rf "$bad/ck_$1" && cp -r "$checkpoint" "$bad/ck_$1"
  echo "$bad/ck_$1"
}
weights_of() { /usr/bin/python3 -c "import yaml, sys; print(yaml.safe_load(open(sys.argv[1] + '/checkpoint.yaml'))['files']['weights'])" "$1"; }
ck="$(damaged flipped)"; w="$ck/$(weights_of "$ck")"
/usr/bin/python3 -c "
import sys; p = sys.argv[1]; d = bytearray(open(p, 'rb').read())
for at in (len(d) // 3, len(d) // 3 + 1, len(d) // 2, len(d) // 2 + 7): d[at] ^= 0xFF
open(p, 'wb').write(bytes(d))" "$w"
expect_error checkpoint_flipped_bytes "sha256|corrupt" \
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$ck" --output "$bad/e2" --set evaluation.max_samples=4
expect_error checkpoint_flipped_bytes_rollout "sha256|corrupt" \
  "$bin/rollout_policy" --checkpoint "$ck" --session "$robot_session" --output "$bad/ro1"
ck="$(damaged truncated)"; w="$ck/$(weights_of "$ck")"
truncate -s 1000 "$w"
expect_error checkpoint_truncated "truncated|size|corrupt" \
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$ck" --output "$bad/e3"
ck="$(damaged missing)"; rm -f "$ck/$(weights_of "$ck")"
expect_error checkpoint_weights_missing "missing|exist" "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$ck" --output "$bad/e4"
ck="$(damaged manifest)"; echo "{ garbage" >"$ck/checkpoint.yaml"
expect_error checkpoint_manifest_garbage "checkpoint.yaml" "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$ck" --output "$bad/e5"
ck="$(damaged attention)"; sed -i 's/attention_dim: 32/attention_dim: 64/' "$ck/checkpoint.yaml"
expect_error checkpoint_edited_attention_dim "do not fit|model section|attention" \
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$ck" --output "$bad/e6"
ck="$(damaged heads)"; sed -i 's/heads: 2/heads: 3/' "$ck/checkpoint.yaml"
expect_error checkpoint_edited_heads "divisible|heads" "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$ck" --output "$bad/e7"
ck="$(damaged rest)"
/usr/bin/python3 -c "
import sys, yaml; p = sys.argv[1] + '/checkpoint.yaml'; d = yaml.safe_load(open(p)); d.pop('rest_pose', None)
yaml.safe_dump(d, open(p, 'w'))" "$ck"
expect_error checkpoint_without_rest_pose "rest pose|retrain" \
  "$bin/rollout_policy" --checkpoint "$ck" --session "$robot_session" --output "$bad/ro2"
expect_error checkpoint_missing_folder "checkpoint" "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$bad/none" --output "$bad/e8"
expect_error checkpoint_resume_other_dataset "but dataset .*raw.h5" \
  "$bin/train_policy" --dataset "$raw_dataset" --checkpoint "$(damaged resume)" --resume --epochs 3 "${tiny_model[@]}"

# extract_poses over a folder of frames with one corrupt: the readable frames get their JSON, the corrupt one
# a warning naming it and exit 1; after the frame is repaired, a second run estimates only what is missing.
frames_dir="$bad/xp_frames"
mkdir -p "$frames_dir"
for name in $(ls "$session/frames" | head -4); do cp "$session/frames/$name" "$frames_dir/"; done
second="$(ls "$frames_dir" | sed -n 2p)"
printf 'not a jpeg' >"$frames_dir/$second"
expect_error extract_poses_corrupt_frame "frame 1 skipped" "$bin/extract_poses" --input "$frames_dir" --out "$bad/xp_json"
expect_true extract_poses_readable_frames_written "the readable frames did not all get their JSON" \
  test "$(ls "$bad/xp_json" | wc -l)" -eq 3
cp "$session/frames/$second" "$frames_dir/$second"
expect_success extract_poses_resumes "$bin/extract_poses" --input "$frames_dir" --out "$bad/xp_json"
expect_true extract_poses_resumed_only_the_missing "the second run estimated frames already done" \
  grep -q "1 estimated, 3 already" "$log_dir/extract_poses_resumes.out"
expect_error extract_poses_missing_input "no such" "$bin/extract_poses" --input "$bad/none" --out "$bad/xp_json2"
expect_error extract_poses_recorded_backend "recorded" \
  "$bin/extract_poses" --input "$frames_dir" --out "$bad/xp_json3" --set backend=recorded
