#!/usr/bin/env bash
# The main job, on a built tree: the paper's experiment at the size of config/pipeline.yaml (or
# DF_PIPELINE_CONFIG), written to ${DF_RUN_DIR:-runs/main}. Two parts, then the report:
#   1. The conditionings (the paper's comparison): one rendered session of `session.style`; a dataset per
#      conditioning (keypoints, plotted, raw) and a diffusion policy trained on each, plus the MSE regression
#      model on keypoints; evaluated on the held-out time blocks against the estimator's keypoints and the
#      clean ground truth beside the simple baselines (eval_<conditioning>[_gt].*); closed loop on a held-out
#      session of another seed (rollout_*_heldout.*); the stages' times (timing.csv).
#   2. Per style (`styles.names`): a training session and held-out sessions of other seeds (a human-facilitated
#      one and the same with the robot in the seat); the keypoints diffusion policy and the MSE model trained
#      on the first, evaluated on the held-out session beside the baselines (styles/<style>/eval.*), and the
#      closed loop on the held-out session for the two and the random-chunk and constant-velocity controls
#      (styles/<style>/rollout_*_heldout.*): motion statistics, distance to the human's, head contingency;
#      and mode coverage at the invitations of further held-out sessions (styles/<style>/modes.*).
#   3. report.md and figures/ (scripts/make-report.py).
# Every step writes its outputs whole (the tools write atomically) and is skipped when they exist, so an
# interrupted run continues where it stopped; delete a file to recompute it.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
config="${DF_PIPELINE_CONFIG:-$DF_SOURCE_DIR/config/pipeline.yaml}"
run_dir="${DF_RUN_DIR:-$DF_SOURCE_DIR/runs/main}"
bin="$DF_BIN_DIR"
learning="$DF_SOURCE_DIR/config/learning.yaml"
closed_loop="$DF_SOURCE_DIR/config/closed_loop.yaml"
mkdir -p "$run_dir"

# One value of the pipeline configuration (Debian's python3-yaml comes with ROS); lists come out
# space-separated.
setting() {
  /usr/bin/python3 -c "
import sys, yaml
v = yaml.safe_load(open(sys.argv[1]))[sys.argv[2]][sys.argv[3]]
print(' '.join(map(str, v)) if isinstance(v, list) else v)" "$config" "$1" "$2"
}
log() { echo "[main] $*"; }
model_sets=(--set "model.attention_dim=$(setting train attention_dim)" --set "model.heads=$(setting train heads)"
            --set "model.feedforward_dim=$(setting train feedforward_dim)")
threads="$(setting train threads)"

# simulate FOLDER STYLE SECONDS SEED human|robot [extra simulate_session arguments...]
simulate() {
  local folder="$1" style="$2" seconds="$3" seed="$4" seat="$5"; shift 5
  [ -f "$folder/session.yaml" ] && return 0
  log "simulating a ${seconds} s $style session (seed $seed, facilitator: $seat) -> $folder"
  rm -rf "$folder"
  "$bin/simulate_session" --out "$folder" --set "style=$style" --set "duration_s=$seconds" --set "seed=$seed" \
    --set "facilitator=$seat" "$@"
}

# dataset SESSION FILE [--set ...]
dataset() {
  local session="$1" file="$2"; shift 2
  [ -f "$file" ] && return 0
  log "building $file"
  "$bin/build_dataset" --session "$session" --output "$file" --config "$learning" "$@"
}

# train DATASET CHECKPOINT EPOCHS STEPS_PER_EPOCH LEARNING_RATE [--set ...]
train() {
  local data="$1" checkpoint="$2" epochs="$3" steps="$4" rate="$5"; shift 5
  [ -f "$checkpoint/checkpoint.yaml" ] && return 0
  log "training $checkpoint"
  "$bin/train_policy" --dataset "$data" --checkpoint "$checkpoint" --config "$learning" --epochs "$epochs" \
    --set "training.max_steps_per_epoch=$steps" --set "training.learning_rate=$rate" \
    --set "training.threads=$threads" "${model_sets[@]}" "$@"
}

# evaluate PREFIX DATASET CHECKPOINT [evaluate_policy arguments...]
evaluate() {
  local prefix="$1" data="$2" checkpoint="$3"; shift 3
  [ -f "$prefix.csv" ] && return 0
  log "evaluating $checkpoint on $data -> $prefix.*"
  "$bin/evaluate_policy" --dataset "$data" --checkpoint "$checkpoint" --output "$prefix" --overwrite \
    --config "$learning" --set "evaluation.threads=$threads" "$@" > /dev/null
}

# rollout NAME ROBOT_SESSION HUMAN_SESSION CHECKPOINT [rollout_policy arguments...]: NAME.csv, NAME.txt, NAME/
rollout() {
  local name="$1" robot="$2" human="$3" checkpoint="$4"; shift 4
  [ -f "$name.csv" ] && return 0
  log "closed loop -> $name"
  "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot" --reference "$human" --output "$name" \
    --config "$closed_loop" --threads "$threads" --metrics "$name.csv" --overwrite "$@" > "$name.txt.tmp"
  mv "$name.txt.tmp" "$name.txt"
}

# ---- 1. The conditionings -------------------------------------------------------------------------------
style="$(setting session style)"; seconds="$(setting session seconds)"; seed="$(setting session seed)"
heldout_seed=$((seed + 1000))
session="$run_dir/session"
if [ ! -f "$session/session.yaml" ]; then
  rm -f "$run_dir/sample_frame.png"
  simulate "$session" "$style" "$seconds" "$seed" human --sample-png "$run_dir/sample_frame.png"
fi
log "facilitator right-wrist displacement of $session (the paper's Table II statistics)"
"$bin/session_stats" "$session"
block_frames="$(setting dataset block_frames)"
evaluate_sets=(--set "evaluation.max_samples=$(setting evaluate max_samples)"
               --set "evaluation.samples=$(setting evaluate samples)")
for conditioning in keypoints plotted raw; do
  dataset "$session" "$run_dir/${conditioning}.h5" --set "dataset.conditioning=$conditioning" \
    --set "dataset.block_frames=$block_frames"
  # The same rows with the simulator's clean poses as targets (Table I against the ground truth).
  dataset "$session" "$run_dir/${conditioning}_gt.h5" --set "dataset.conditioning=$conditioning" \
    --set "dataset.block_frames=$block_frames" --set dataset.action_source=ground_truth
  train "$run_dir/${conditioning}.h5" "$run_dir/policy_${conditioning}" "$(setting train epochs)" \
    "$(setting train max_steps_per_epoch)" "$(setting train learning_rate)"
  baseline_args=()
  if [ "$conditioning" = keypoints ]; then
    train "$run_dir/keypoints.h5" "$run_dir/policy_keypoints_mse" "$(setting train epochs)" \
      "$(setting train max_steps_per_epoch)" "$(setting train learning_rate)" --set model.kind=mse
    baseline_args=(--baseline "$run_dir/policy_keypoints_mse")
  fi
  for target in "" _gt; do
    evaluate "$run_dir/eval_${conditioning}${target}" "$run_dir/${conditioning}${target}.h5" \
      "$run_dir/policy_${conditioning}" "${baseline_args[@]}" --session "$session" \
      --train-dataset "$run_dir/${conditioning}.h5" "${evaluate_sets[@]}"
  done
done
simulate "$run_dir/session_heldout" "$style" "$seconds" "$heldout_seed" human --keypoints-only
simulate "$run_dir/session_heldout_robot" "$style" "$seconds" "$heldout_seed" robot --keypoints-only
for policy in keypoints plotted keypoints_mse; do
  rollout "$run_dir/rollout_${policy}_heldout" "$run_dir/session_heldout_robot" "$run_dir/session_heldout" \
    "$run_dir/policy_${policy}"
done
if [ ! -f "$run_dir/timing.csv" ]; then
  log "timing the stages from the frame to the observation (pose_benchmark, pose_plot_benchmark) -> timing.csv"
  "$DF_SOURCE_DIR/scripts/benchmark-stages.sh" "$run_dir/timing.csv"
fi

# ---- 2. Per style ------------------------------------------------------------------------------------------
style_seed="$(setting styles seed)"
for s in $(setting styles names); do
  dir="$run_dir/styles/$s"
  mkdir -p "$dir"
  simulate "$dir/session_train" "$s" "$(setting styles train_seconds)" "$style_seed" human --keypoints-only
  simulate "$dir/session_heldout" "$s" "$(setting styles heldout_seconds)" $((style_seed + 1000)) human \
    --keypoints-only
  simulate "$dir/session_heldout_robot" "$s" "$(setting styles heldout_seconds)" $((style_seed + 1000)) robot \
    --keypoints-only
  dataset "$dir/session_train" "$dir/train.h5"
  dataset "$dir/session_heldout" "$dir/heldout.h5" --set dataset.eval_fraction=1
  # The two models train at once, one libtorch thread each on the two cores.
  style_training=("$(setting styles epochs)" "$(setting styles max_steps_per_epoch)" "$(setting styles learning_rate)")
  train "$dir/train.h5" "$dir/policy_keypoints" "${style_training[@]}" --set model.kind=diffusion &
  diffusion_training=$!
  train "$dir/train.h5" "$dir/policy_keypoints_mse" "${style_training[@]}" --set model.kind=mse
  wait "$diffusion_training"
  evaluate "$dir/eval" "$dir/heldout.h5" "$dir/policy_keypoints" --baseline "$dir/policy_keypoints_mse" \
    --session "$dir/session_heldout" --train-dataset "$dir/train.h5" --set evaluation.split=all \
    --set "evaluation.max_samples=$(setting styles eval_samples)" --set "evaluation.samples=$(setting styles samples)"
  for policy in keypoints keypoints_mse; do
    rollout "$dir/rollout_${policy}_heldout" "$dir/session_heldout_robot" "$dir/session_heldout" \
      "$dir/policy_${policy}"
  done
  for control in random_chunk constant_velocity; do
    rollout "$dir/rollout_${control}_heldout" "$dir/session_heldout_robot" "$dir/session_heldout" \
      "$dir/policy_keypoints" --baseline "$control" --dataset "$dir/train.h5"
  done
  if [ ! -f "$dir/modes.csv" ]; then
    log "mode coverage at invitations (counterfactual copies of held-out sessions) -> $dir/modes.*"
    "$bin/evaluate_modes" --checkpoint "$dir/policy_keypoints" --baseline "$dir/policy_keypoints_mse" \
      --train-dataset "$dir/train.h5" --output "$dir/modes" --overwrite --samples "$(setting styles samples)" \
      --sessions "$(setting modes sessions)" --threads "$threads" --set "style=$s" \
      --set "duration_s=$(setting modes seconds)" --set "seed=$((style_seed + 2000))" \
      --set "discussion.invite_pause_prob=$(setting modes invite_pause_prob)" > /dev/null
  fi
done

# ---- 3. The report -----------------------------------------------------------------------------------------
log "writing $run_dir/report.md and $run_dir/figures/"
/usr/bin/python3 "$DF_SOURCE_DIR/scripts/make-report.py" "$run_dir"
echo
for conditioning in keypoints plotted raw; do cat "$run_dir/eval_${conditioning}.md"; echo; done
for s in $(setting styles names); do
  echo "[main] $s, held-out session:"; cat "$run_dir/styles/$s/eval.md"; echo
  for policy in keypoints keypoints_mse random_chunk constant_velocity; do
    grep -E "Wasserstein|head at turn" "$run_dir/styles/$s/rollout_${policy}_heldout.txt" | sed "s/^/  $policy: /"
  done
  cat "$run_dir/styles/$s/modes.md"
done
log "report: $run_dir/report.md"
