# Outputs: no tool replaces an existing file or folder without --overwrite (or --resume), none writes over
# one of its own inputs, a folder, a device or into a missing parent it cannot make; each is refused before
# any work. Sourced by fault_injection.sh.

out="$work/outputs"
mkdir -p "$out"
echo "results" >"$out/existing.csv"
echo "results" >"$out/existing.md"
echo "results" >"$out/existing_samples.csv"
echo "not a folder" >"$out/plain_file"
for path in "$out/existing.csv" "$out/plain_file"; do remember "$path"; done

# simulate_session
expect_error sim_out_exists "already holds a session" "$bin/simulate_session" --out "$session" --set duration_s=1
expect_intact sim_out_exists_intact "$session"
expect_error sim_sample_png_exists "exists|overwrit" \
  "$bin/simulate_session" --out "$out/new_sim" --set duration_s=1 --sample-png "$out/existing.csv"
expect_intact sim_sample_png_intact "$out/existing.csv"
expect_error sim_sample_png_folder "folder" "$bin/simulate_session" --out "$out/new_sim2" --set duration_s=1 --sample-png "$out"

# build_dataset
expect_error dataset_exists "exists|overwrit" "$bin/build_dataset" --session "$session" --output "$dataset" "${small_sets[@]}"
expect_intact dataset_exists_intact "$dataset"
expect_error dataset_over_session_yaml "input|session" "$bin/build_dataset" --session "$session" --output "$session/session.yaml" --overwrite
expect_intact dataset_over_session_yaml_intact "$session"
expect_error dataset_is_folder "folder" "$bin/build_dataset" --session "$session" --output "$out" --overwrite
expect_error dataset_is_device "device|regular" "$bin/build_dataset" --session "$session" --output /dev/full --overwrite
expect_error dataset_parent_is_file "folder" "$bin/build_dataset" --session "$session" --output "$out/plain_file/d.h5"
expect_intact dataset_parent_is_file_intact "$out/plain_file"
expect_error dataset_over_config "input|config" \
  "$bin/build_dataset" --session "$session" --output "$out/existing.csv" --config "$out/existing.csv" --overwrite
expect_intact dataset_over_config_intact "$out/existing.csv"
# build_dataset of several sessions: every session folder is an input, each is checked, and the dataset of
# several serves training, not evaluate_policy (which replays one session)
expect_error dataset_into_second_session "input|session" \
  "$bin/build_dataset" --session "$session" --output "$robot_session/d.h5" "${small_sets[@]}" "$robot_session"
expect_error dataset_second_session_robot "robot" \
  "$bin/build_dataset" --session "$session" --output "$out/two.h5" "${small_sets[@]}" "$robot_session"
expect_error dataset_second_session_missing "missing_session|does not exist|no session" \
  "$bin/build_dataset" --session "$session" --output "$out/two.h5" "${small_sets[@]}" "$out/missing_session"
expect_success dataset_two_sessions "$bin/build_dataset" --session "$session" --output "$out/two.h5" \
  "${small_sets[@]}" "$session"
expect_error eval_two_session_dataset "holds 2 sessions" \
  "$bin/evaluate_policy" --dataset "$out/two.h5" --checkpoint "$checkpoint" --output "$out/eval_two"
expect_success train_two_session_dataset "$bin/train_policy" --dataset "$out/two.h5" --checkpoint "$out/two_ckpt" \
  --epochs 1 --set training.max_steps_per_epoch=2

# train_policy
expect_error train_checkpoint_exists "resume|exists|holds" "$bin/train_policy" --dataset "$dataset" --checkpoint "$checkpoint" --epochs 1
expect_intact train_checkpoint_exists_intact "$checkpoint"
expect_error train_checkpoint_is_file "folder|file" "$bin/train_policy" --dataset "$dataset" --checkpoint "$out/plain_file" --epochs 1
expect_intact train_checkpoint_is_file_intact "$out/plain_file"
expect_error train_checkpoint_is_dataset "folder|file|input" "$bin/train_policy" --dataset "$dataset" --checkpoint "$dataset" --epochs 1
expect_error train_checkpoint_under_file "folder|file|create" \
  "$bin/train_policy" --dataset "$dataset" --checkpoint "$out/plain_file/ckpt" --epochs 1

# session_to_bag
expect_error bag_exists "exists|overwrit" "$bin/session_to_bag" "$session" "$bag"
expect_intact bag_exists_intact "$bag"
expect_error bag_into_session "input|session" "$bin/session_to_bag" "$session" "$session/session.yaml" --overwrite
expect_error bag_is_device "device|regular" "$bin/session_to_bag" "$session" /dev/full --overwrite
expect_error bag_is_folder "folder" "$bin/session_to_bag" "$session" "$out" --overwrite

# evaluate_policy (results are checked before the evaluation runs)
expect_error eval_results_exist "exists|overwrit" \
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" --output "$out/existing"
expect_intact eval_results_exist_intact "$out/existing.csv"
expect_error eval_results_in_session "input|session" \
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" --session "$session" --output "$session/eval" --overwrite
expect_intact eval_results_in_session_intact "$session"
expect_success eval_writes "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" --output "$out/eval" \
  --set evaluation.max_samples=6 --set evaluation.samples=2 --set evaluation.bootstrap_resamples=50
expect_error eval_rerun_without_overwrite "exists|overwrit" \
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" --output "$out/eval" --set evaluation.max_samples=6

# rollout_policy
expect_error rollout_output_exists "already holds a session" \
  "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" --output "$session"
expect_intact rollout_output_exists_intact "$session"
expect_error rollout_output_is_input "input|session|itself" \
  "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" --output "$robot_session" --overwrite
expect_intact rollout_output_is_input_intact "$robot_session"

# rollout_policy with a control policy, and its figures as CSV (the experiment's report reads them)
expect_success rollout_baseline_metrics "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" \
  --output "$out/rollout_random" --baseline random_chunk --dataset "$dataset" --reference "$session" \
  --metrics "$out/rollout_random.csv"
expect_true rollout_metrics_rows "the metrics CSV lacks its header or the robot's and the human's rows" \
  bash -c "head -1 '$out/rollout_random.csv' | grep -qx 'policy,who,metric,state,mean,low,high,count' &&
           grep -q '^random_chunk,robot,wrist_w1,all,' '$out/rollout_random.csv' &&
           grep -q '^random_chunk,human,wrist_mean,all,' '$out/rollout_random.csv'"
expect_error rollout_baseline_needs_dataset "needs --dataset" \
  "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" --output "$out/rollout_r2" \
  --baseline random_chunk
expect_error rollout_metrics_onto_input "input|itself|same" \
  "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" --output "$out/rollout_r3" \
  --baseline random_chunk --dataset "$dataset" --metrics "$dataset"
expect_intact rollout_metrics_onto_input_intact "$dataset"
expect_error eval_train_dataset_other_spec "conditioning" \
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" --output "$out/eval_other" \
  --train-dataset "$raw_dataset" --set evaluation.max_samples=6

# plot_keypoints
expect_success plot_writes "$bin/plot_keypoints" --input "$session" --out "$out/plots" --max-frames 3
remember "$out/plots"
expect_error plot_rerun_without_overwrite "already holds|overwrit" "$bin/plot_keypoints" --input "$session" --out "$out/plots" --max-frames 3
expect_intact plot_rerun_intact "$out/plots"
expect_error plot_into_input "input|inside" "$bin/plot_keypoints" --input "$session" --out "$session/keypoints" --max-frames 3
expect_intact plot_into_input_intact "$session"

# import_recording (the rollout's video beside the robot session's OpenPose JSON folder: the same frames)
expect_success rollout_writes "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" \
  --output "$out/rollout" --video "$out/rollout.avi"
expect_error import_out_exists "already holds a session" \
  "$bin/import_recording" --video "$out/rollout.avi" --keypoints "$robot_session/keypoints" --out "$session" --facilitator-id 0
expect_intact import_out_exists_intact "$session"
expect_error import_out_is_input "input|inside|keypoints" \
  "$bin/import_recording" --video "$out/rollout.avi" --keypoints "$robot_session/keypoints" \
  --out "$robot_session/keypoints" --facilitator-id 0 --overwrite
expect_intact import_out_is_input_intact "$robot_session"
