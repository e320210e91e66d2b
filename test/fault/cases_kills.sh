# kill -9 at random points (seeded; the delays are printed) of the long-running writers: build_dataset,
# train_policy and session_to_bag, each replacing a previous output. After each kill the previous output
# is bit-identical (or, when the run had already finished, the new one is whole), and the next run, not
# killed, succeeds despite whatever the kill left behind. Sourced by fault_injection.sh.

kills="$work/kills"
mkdir -p "$kills"
kill_rounds=3

# build_dataset --overwrite (raw conditioning: seconds of JPEG decoding to interrupt)
cp "$raw_dataset" "$kills/raw.h5"
for round in $(seq 1 "$kill_rounds"); do
  remember "$kills/raw.h5"
  delay="$(random_delay 0.2 2.5)"
  echo "      build_dataset killed after ${delay} s"
  if kill_at "kill_build_dataset_$round" "$delay" "$bin/build_dataset" --session "$session" --output "$kills/raw.h5" \
    "${small_sets[@]}" --set dataset.conditioning=raw --overwrite; then
    expect_intact "kill_build_dataset_${round}_previous_intact" "$kills/raw.h5"
  else
    expect_success "kill_build_dataset_${round}_finished_whole" "$bin/train_policy" --dataset "$kills/raw.h5" \
      --checkpoint "$kills/probe_$round" --epochs 1 "${tiny_model[@]}" --set training.max_steps_per_epoch=1
  fi
done
expect_success kill_build_dataset_next_run "$bin/build_dataset" --session "$session" --output "$kills/raw.h5" \
  "${small_sets[@]}" --set dataset.conditioning=raw --overwrite
expect_success kill_build_dataset_result_trains "$bin/train_policy" --dataset "$kills/raw.h5" --checkpoint "$kills/raw_ckpt" \
  --epochs 1 "${tiny_model[@]}" --set training.max_steps_per_epoch=1

# train_policy --resume (each epoch saves a checkpoint; a kill may land in training or in a save)
rm -rf "$kills/ck" && cp -r "$checkpoint" "$kills/ck"
epochs=2
for round in $(seq 1 "$kill_rounds"); do
  epochs=$((epochs + 2))
  delay="$(random_delay 0.5 4.0)"
  echo "      train_policy killed after ${delay} s"
  kill_at "kill_train_$round" "$delay" "$bin/train_policy" --dataset "$dataset" --checkpoint "$kills/ck" --resume \
    --epochs "$epochs" "${tiny_model[@]}" --set training.max_steps_per_epoch=40 || true
  expect_true "kill_train_${round}_checkpoint_consistent" "the checkpoint's files do not match its manifest" \
    checkpoint_consistent "$kills/ck"
  expect_success "kill_train_${round}_resumes" "$bin/train_policy" --dataset "$dataset" --checkpoint "$kills/ck" --resume \
    --epochs "$epochs" "${tiny_model[@]}"
done
expect_true kill_train_final_consistent "the checkpoint's files do not match its manifest" checkpoint_consistent "$kills/ck"

# session_to_bag --overwrite
cp "$bag" "$kills/session.bag"
for round in $(seq 1 "$kill_rounds"); do
  remember "$kills/session.bag"
  delay="$(random_delay 0.1 1.5)"
  echo "      session_to_bag killed after ${delay} s"
  if kill_at "kill_bag_$round" "$delay" "$bin/session_to_bag" "$session" "$kills/session.bag" --overwrite; then
    expect_intact "kill_bag_${round}_previous_intact" "$kills/session.bag"
  else
    expect_true "kill_bag_${round}_finished_whole" "the finished bag is not readable" rosbag info "$kills/session.bag"
  fi
done
expect_success kill_bag_next_run "$bin/session_to_bag" "$session" "$kills/session.bag" --overwrite
expect_true kill_bag_result_readable "the bag is not readable" rosbag info "$kills/session.bag"
expect_no_temporaries kill_bag_no_temporaries "$kills"
