#!/usr/bin/env bash
# The main job, on a built tree: simulate -> dataset (keypoints, plotted, raw) -> train -> evaluate, then one
# table of displacement errors and processing time per decision beside predict-no-motion; then the closed
# loop: the same session with a robot in the facilitator's seat, and a held-out session of another seed, the
# keypoints and plotted policies driving its generated pose (rollout_policy), beside the human facilitator. Settings: config/pipeline.yaml
# (or DF_PIPELINE_CONFIG). Output: ${DF_RUN_DIR:-runs/main}; an existing run folder is reused step by step
# (a finished step is skipped), so an interrupted run continues where it stopped.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
config="${DF_PIPELINE_CONFIG:-$DF_SOURCE_DIR/config/pipeline.yaml}"
run_dir="${DF_RUN_DIR:-$DF_SOURCE_DIR/runs/main}"
bin="$DF_BIN_DIR"
mkdir -p "$run_dir"

# One value of the pipeline configuration (Debian's python3-yaml comes with ROS).
setting() { /usr/bin/python3 -c "import sys, yaml; c = yaml.safe_load(open(sys.argv[1])); print(c[sys.argv[2]][sys.argv[3]])" "$config" "$1" "$2"; }
style="$(setting session style)"; seconds="$(setting session seconds)"; seed="$(setting session seed)"
model_sets=(--set "model.attention_dim=$(setting train attention_dim)" --set "model.heads=$(setting train heads)"
            --set "model.feedforward_dim=$(setting train feedforward_dim)")
threads="$(setting train threads)"

session="$run_dir/session"
if [ ! -f "$session/session.yaml" ]; then
  echo "[main] 1/6 simulating a ${seconds} s $style session (seed $seed) -> $session"
  rm -rf "$session" "$run_dir/sample_frame.png"
  "$bin/simulate_session" --out "$session" --set "style=$style" --set "duration_s=$seconds" --set "seed=$seed" \
    --sample-png "$run_dir/sample_frame.png"
else
  echo "[main] 1/6 session exists: $session"
fi
echo "[main] 2/6 facilitator right-wrist displacement (the paper's Table II statistics)"
"$bin/session_stats" "$session"

for conditioning in keypoints plotted raw; do
  dataset="$run_dir/${conditioning}.h5"
  if [ ! -f "$dataset" ]; then
    echo "[main] 3/6 building the $conditioning dataset -> $dataset"
    "$bin/build_dataset" --session "$session" --output "$dataset" --config "$DF_SOURCE_DIR/config/learning.yaml" \
      --set "dataset.conditioning=$conditioning" --set "dataset.block_frames=$(setting dataset block_frames)"
  fi
  checkpoint="$run_dir/policy_${conditioning}"
  if [ ! -f "$checkpoint/checkpoint.yaml" ]; then
    echo "[main] 4/6 training the $conditioning diffusion policy -> $checkpoint"
    "$bin/train_policy" --dataset "$dataset" --checkpoint "$checkpoint" --config "$DF_SOURCE_DIR/config/learning.yaml" \
      --epochs "$(setting train epochs)" --set "training.max_steps_per_epoch=$(setting train max_steps_per_epoch)" \
      --set "training.learning_rate=$(setting train learning_rate)" --set "training.threads=$threads" "${model_sets[@]}"
  fi
  # The regression model on the same backbone (model.kind mse), for the keypoints conditioning: beside the
  # diffusion policy in the evaluation and in the closed loop.
  baseline_args=()
  if [ "$conditioning" = keypoints ]; then
    mse_checkpoint="$run_dir/policy_keypoints_mse"
    if [ ! -f "$mse_checkpoint/checkpoint.yaml" ]; then
      echo "[main] 4/6 training the keypoints MSE regression model -> $mse_checkpoint"
      "$bin/train_policy" --dataset "$dataset" --checkpoint "$mse_checkpoint" \
        --config "$DF_SOURCE_DIR/config/learning.yaml" --epochs "$(setting train epochs)" \
        --set "training.max_steps_per_epoch=$(setting train max_steps_per_epoch)" \
        --set "training.learning_rate=$(setting train learning_rate)" --set "training.threads=$threads" \
        --set model.kind=mse "${model_sets[@]}"
    fi
    baseline_args=(--baseline "$mse_checkpoint")
  fi
  echo "[main] 5/6 evaluating the $conditioning policy on the held-out blocks"
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" "${baseline_args[@]}" --session "$session" \
    --output "$run_dir/eval_${conditioning}" --overwrite --config "$DF_SOURCE_DIR/config/learning.yaml" \
    --set "evaluation.max_samples=$(setting evaluate max_samples)" \
    --set "evaluation.samples=$(setting evaluate samples)" --set "evaluation.threads=$threads"
done

robot_session="$run_dir/session_robot"
if [ ! -f "$robot_session/session.yaml" ]; then
  echo "[main] 6/6 the same session with a robot in the facilitator's seat -> $robot_session"
  "$bin/simulate_session" --out "$robot_session" --set "style=$style" --set "duration_s=$seconds" --set "seed=$seed" \
    --set facilitator=robot --keypoints-only
fi
# A held-out pair too: a session of another seed (participants and facilitator the policies never saw), with
# its human facilitator as the reference and the same session with the robot in the seat.
heldout_seed=$((seed + 1000))
heldout_session="$run_dir/session_heldout"
heldout_robot="$run_dir/session_heldout_robot"
for pair in "$heldout_session:human" "$heldout_robot:robot"; do
  folder="${pair%%:*}"
  if [ ! -f "$folder/session.yaml" ]; then
    echo "[main] 6/6 a held-out $style session (seed $heldout_seed, facilitator: ${pair##*:}) -> $folder"
    facilitator_set=()
    [ "${pair##*:}" = robot ] && facilitator_set=(--set facilitator=robot)
    "$bin/simulate_session" --out "$folder" --set "style=$style" --set "duration_s=$seconds" \
      --set "seed=$heldout_seed" "${facilitator_set[@]}" --keypoints-only
  fi
done
for policy in keypoints plotted keypoints_mse; do
  for split in training heldout; do
    if [ "$split" = training ]; then
      input="$robot_session" reference="$session" name="rollout_${policy}"
    else
      input="$heldout_robot" reference="$heldout_session" name="rollout_${policy}_heldout"
    fi
    echo "[main] 6/6 closed loop ($split session): the $policy policy drives the robot's own pose -> $run_dir/$name"
    "$bin/rollout_policy" --checkpoint "$run_dir/policy_${policy}" --session "$input" \
      --output "$run_dir/$name" --reference "$reference" --config "$DF_SOURCE_DIR/config/closed_loop.yaml" \
      --threads "$threads" --overwrite | tee "$run_dir/$name.txt"
  done
done

echo
echo "[main] results ($run_dir/eval_*.md): displacement errors in pixels of the 1920x960 frame, time per decision"
for conditioning in keypoints plotted raw; do cat "$run_dir/eval_${conditioning}.md"; echo; done
echo "[main] closed loop ($run_dir/rollout_*.txt): the robot's generated facilitator beside the human's, on the"
echo "       training session's participants and on a held-out session's (seed $heldout_seed)"
for policy in keypoints plotted keypoints_mse; do
  for name in "rollout_${policy}" "rollout_${policy}_heldout"; do cat "$run_dir/$name.txt"; echo; done
done
