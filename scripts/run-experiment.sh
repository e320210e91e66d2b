#!/usr/bin/env bash
# The main job, on a built tree: the paper's experiment at the size of config/pipeline.yaml (or
# DF_PIPELINE_CONFIG), written to ${DF_RUN_DIR:-runs/main}. Two parts, then the report:
#   1. The conditionings (the paper's comparison): one rendered session of `session.style`; a dataset per
#      conditioning (keypoints, plotted, raw) and a diffusion policy trained on each, plus the MSE regression
#      model on keypoints; evaluated on the held-out time blocks against the estimator's keypoints and the
#      clean ground truth beside the simple baselines (eval_<conditioning>[_gt].*); closed loop on a held-out
#      session of another seed (rollout_*_heldout.*); the stages' times (timing.csv).
#   2. Per style (`styles.names`): several training sessions (`styles.train_sessions`, seeds styles.seed + k)
#      and held-out sessions of other seeds (a human-facilitated one and the same with the robot in the seat;
#      a validation session, the training's loss probe, which selects the served epoch: `styles.best_epoch`);
#      the keypoints diffusion policy and the MSE model trained on one dataset of the training sessions,
#      evaluated on the held-out session beside the baselines (styles/<style>/eval.*), and the
#      closed loop on the held-out session for the two and the random-chunk and constant-velocity controls
#      (styles/<style>/rollout_*_heldout.*): motion statistics, distance to the human's, head contingency;
#      mode coverage at the invitations of further held-out sessions (styles/<style>/modes.*); and the
#      diffusion policy sampled by plain DDPM (M = 0) beside Diffusion-X, open loop, at invitations and in
#      the closed loop (styles/<style>/*_ddpm.*, rollout_keypoints_ddpm_heldout.*); and the two models shown
#      another moment's observation (styles/<style>/eval_shuffled.*): whether they use what they see.
#   Steps that do not depend on each other run two at a time, one on each core.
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
# The parts to run (`parts:`, default both): a larger run may repeat part 2 only.
parts="$(/usr/bin/python3 -c "
import sys, yaml
parts = yaml.safe_load(open(sys.argv[1])).get('parts', ['conditionings', 'styles'])
unknown = set(parts) - {'conditionings', 'styles'}
if unknown: sys.exit(sys.argv[1] + ': parts: unknown ' + ', '.join(sorted(unknown)) + ' (conditionings, styles)')
print(' '.join(parts))" "$config")"
runs_part() { [[ " $parts " == *" $1 "* ]]; }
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

# dataset "SESSIONS" FILE [--set ...]: one dataset of the sessions, one folder a line (so a folder may hold spaces)
dataset() {
  local sessions file="$2"
  mapfile -t sessions <<< "$1"
  shift 2
  [ -f "$file" ] && return 0
  log "building $file"
  "$bin/build_dataset" --session "${sessions[0]}" --output "$file" --config "$learning" "$@" "${sessions[@]:1}"
}

# train DATASET CHECKPOINT EPOCHS STEPS_PER_EPOCH LEARNING_RATE [--set ...]. A checkpoint is saved after
# every epoch, so an interrupted training is resumed (train_policy --resume returns at once when all epochs
# are done).
train() {
  local data="$1" checkpoint="$2" epochs="$3" steps="$4" rate="$5"; shift 5
  local resume=()
  if [ -f "$checkpoint/checkpoint.yaml" ]; then
    resume=(--resume)
  else
    log "training $checkpoint"
  fi
  "$bin/train_policy" --dataset "$data" --checkpoint "$checkpoint" --config "$learning" --epochs "$epochs" \
    --set "training.max_steps_per_epoch=$steps" --set "training.learning_rate=$rate" \
    --set "training.threads=$threads" "${model_sets[@]}" "${resume[@]}" "$@"
}

# evaluate PREFIX DATASET CHECKPOINT [evaluate_policy arguments...]
evaluate() {
  local prefix="$1" data="$2" checkpoint="$3"; shift 3
  [ -f "${prefix}_samples.csv" ] && return 0  # evaluate_policy writes it last
  log "evaluating $checkpoint on $data -> $prefix.*"
  "$bin/evaluate_policy" --dataset "$data" --checkpoint "$checkpoint" --output "$prefix" --overwrite \
    --config "$learning" --set "evaluation.threads=$threads" "$@" > /dev/null
}

# rollout NAME ROBOT_SESSION HUMAN_SESSION CHECKPOINT [rollout_policy arguments...]: NAME.csv, NAME.txt, NAME/
rollout() {
  local name="$1" robot="$2" human="$3" checkpoint="$4"; shift 4
  [ -f "$name.txt" ] && return 0  # moved into place last
  log "closed loop -> $name"
  "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot" --reference "$human" --output "$name" \
    --config "$closed_loop" --threads "$threads" --metrics "$name.csv" --overwrite "$@" > "$name.txt.tmp"
  mv "$name.txt.tmp" "$name.txt"
}

# pair "COMMAND A..." "COMMAND B...": the two at once, one on each core (each tool runs one thread); fails
# when either fails.
pair() {
  eval "$1" &
  local first=$!
  eval "$2"
  wait "$first"
}

# modes DIR PREFIX STYLE [evaluate_modes arguments...]: mode coverage at invitations -> DIR/PREFIX.*
modes() {
  local dir="$1" prefix="$2" style="$3"; shift 3
  [ -f "$dir/$prefix.md" ] && return 0  # evaluate_modes writes it last
  log "mode coverage at invitations (counterfactual copies of held-out sessions) -> $dir/$prefix.*"
  "$bin/evaluate_modes" --checkpoint "$dir/policy_keypoints" --output "$dir/$prefix" --overwrite \
    --samples "$(setting styles samples)" --sessions "$(setting modes sessions)" --threads "$threads" \
    --set "style=$style" --set "duration_s=$(setting modes seconds)" --set "seed=$((style_seed + 2000))" \
    --set "discussion.invite_pause_prob=$(setting modes invite_pause_prob)" "$@" > /dev/null
}

# ---- 1. The conditionings -------------------------------------------------------------------------------
if runs_part conditionings; then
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
for conditioning in keypoints plotted raw; do
  dataset "$session" "$run_dir/${conditioning}.h5" --set "dataset.conditioning=$conditioning" \
    --set "dataset.block_frames=$block_frames"
  # The same rows with the simulator's clean poses as targets (Table I against the ground truth).
  dataset "$session" "$run_dir/${conditioning}_gt.h5" --set "dataset.conditioning=$conditioning" \
    --set "dataset.block_frames=$block_frames" --set dataset.action_source=ground_truth
done
training=("$(setting train epochs)" "$(setting train max_steps_per_epoch)" "$(setting train learning_rate)")
pair 'train "$run_dir/keypoints.h5" "$run_dir/policy_keypoints" "${training[@]}"' \
     'train "$run_dir/keypoints.h5" "$run_dir/policy_keypoints_mse" "${training[@]}" --set model.kind=mse'
pair 'train "$run_dir/plotted.h5" "$run_dir/policy_plotted" "${training[@]}"' \
     'train "$run_dir/raw.h5" "$run_dir/policy_raw" "${training[@]}"'
evaluate_sets=(--set "evaluation.max_samples=$(setting evaluate max_samples)"
               --set "evaluation.samples=$(setting evaluate samples)")
for conditioning in keypoints plotted raw; do
  baseline_args=()
  [ "$conditioning" = keypoints ] && baseline_args=(--baseline "$run_dir/policy_keypoints_mse")
  # eval_<c> against the estimator's keypoints and eval_<c>_gt against the clean poses, at once.
  pair 'evaluate "$run_dir/eval_${conditioning}" "$run_dir/${conditioning}.h5" "$run_dir/policy_${conditioning}" \
          "${baseline_args[@]}" --session "$session" --train-dataset "$run_dir/${conditioning}.h5" "${evaluate_sets[@]}"' \
       'evaluate "$run_dir/eval_${conditioning}_gt" "$run_dir/${conditioning}_gt.h5" "$run_dir/policy_${conditioning}" \
          "${baseline_args[@]}" --session "$session" --train-dataset "$run_dir/${conditioning}.h5" "${evaluate_sets[@]}"'
done
simulate "$run_dir/session_heldout" "$style" "$seconds" "$heldout_seed" human --keypoints-only
simulate "$run_dir/session_heldout_robot" "$style" "$seconds" "$heldout_seed" robot --keypoints-only
heldout_pair=("$run_dir/session_heldout_robot" "$run_dir/session_heldout")
pair 'rollout "$run_dir/rollout_keypoints_heldout" "${heldout_pair[@]}" "$run_dir/policy_keypoints"' \
     'rollout "$run_dir/rollout_plotted_heldout" "${heldout_pair[@]}" "$run_dir/policy_plotted"'
rollout "$run_dir/rollout_keypoints_mse_heldout" "${heldout_pair[@]}" "$run_dir/policy_keypoints_mse"
if [ ! -f "$run_dir/timing.csv" ]; then
  # Alone on the machine: nothing else of the run is running now.
  log "timing the stages from the frame to the observation (pose_benchmark, pose_plot_benchmark) -> timing.csv"
  "$DF_SOURCE_DIR/scripts/benchmark-stages.sh" "$run_dir/timing.csv"
fi
fi  # conditionings

# ---- 2. Per style ------------------------------------------------------------------------------------------
style_seed="$(setting styles seed)"
style_names="$(runs_part styles && setting styles names || true)"
for s in $style_names; do
  dir="$run_dir/styles/$s"
  mkdir -p "$dir"
  # Several discussions, each with its own bodies and seating, so that the held-out session's are new but
  # not unlike anything trained on.
  train_sessions=()
  for ((k = 0; k < $(setting styles train_sessions); k++)); do
    simulate "$dir/session_train_$k" "$s" "$(setting styles train_seconds)" $((style_seed + k)) human --keypoints-only
    train_sessions+=("$dir/session_train_$k")
  done
  simulate "$dir/session_heldout" "$s" "$(setting styles heldout_seconds)" $((style_seed + 1000)) human \
    --keypoints-only
  simulate "$dir/session_heldout_robot" "$s" "$(setting styles heldout_seconds)" $((style_seed + 1000)) robot \
    --keypoints-only
  # A third discussion, scored by nothing: the loss probe's (training.validation_rows), which gives the
  # report's overfit gap and, with training.best_epoch, selects the served epoch. Probing the held-out
  # session instead would select on the rows the policy is scored on.
  simulate "$dir/session_validation" "$s" "$(setting styles validation_seconds)" $((style_seed + 7000)) human \
    --keypoints-only
  dataset "$(printf '%s\n' "${train_sessions[@]}")" "$dir/train.h5"
  dataset "$dir/session_heldout" "$dir/heldout.h5" --set dataset.eval_fraction=1
  dataset "$dir/session_validation" "$dir/validation.h5" --set dataset.eval_fraction=1
  style_training=("$(setting styles epochs)" "$(setting styles max_steps_per_epoch)" "$(setting styles learning_rate)"
                  --set "training.best_epoch=$(setting styles best_epoch)" --held-out-dataset "$dir/validation.h5")
  pair 'train "$dir/train.h5" "$dir/policy_keypoints" "${style_training[@]}" --set model.kind=diffusion' \
       'train "$dir/train.h5" "$dir/policy_keypoints_mse" "${style_training[@]}" --set model.kind=mse'
  style_eval=(--session "$dir/session_heldout" --set evaluation.split=all
              --set "evaluation.max_samples=$(setting styles eval_samples)"
              --set "evaluation.samples=$(setting styles samples)")
  heldout_pair=("$dir/session_heldout_robot" "$dir/session_heldout")
  pair 'evaluate "$dir/eval" "$dir/heldout.h5" "$dir/policy_keypoints" --baseline "$dir/policy_keypoints_mse" \
          --train-dataset "$dir/train.h5" "${style_eval[@]}"' \
       'rollout "$dir/rollout_keypoints_heldout" "${heldout_pair[@]}" "$dir/policy_keypoints"'
  pair 'modes "$dir" modes "$s" --baseline "$dir/policy_keypoints_mse" --train-dataset "$dir/train.h5"' \
       'rollout "$dir/rollout_keypoints_mse_heldout" "${heldout_pair[@]}" "$dir/policy_keypoints_mse"
        for control in random_chunk constant_velocity; do
          rollout "$dir/rollout_${control}_heldout" "${heldout_pair[@]}" "$dir/policy_keypoints" \
            --baseline "$control" --dataset "$dir/train.h5"
        done'
  # The sampler ablation: the same diffusion checkpoint sampled by plain DDPM (M = 0), no baselines again,
  # open loop, at invitations and in the closed loop.
  pair 'evaluate "$dir/eval_ddpm" "$dir/heldout.h5" "$dir/policy_keypoints" --baselines none "${style_eval[@]}" \
          --set evaluation.sampler=ddpm
        rollout "$dir/rollout_keypoints_ddpm_heldout" "${heldout_pair[@]}" "$dir/policy_keypoints" \
          --sampler ddpm --label keypoints_ddpm' \
       'modes "$dir" modes_ddpm "$s" --sampler ddpm
        evaluate "$dir/eval_shuffled" "$dir/heldout.h5" "$dir/policy_keypoints" \
          --baseline "$dir/policy_keypoints_mse" --baselines none "${style_eval[@]}" \
          --set evaluation.shuffled_observations=true'
done

# ---- 3. The report -----------------------------------------------------------------------------------------
log "writing $run_dir/report.md and $run_dir/figures/"
/usr/bin/python3 "$DF_SOURCE_DIR/scripts/make-report.py" "$run_dir"
echo
if runs_part conditionings; then
  for conditioning in keypoints plotted raw; do cat "$run_dir/eval_${conditioning}.md"; echo; done
fi
for s in $style_names; do
  echo "[main] $s, held-out session:"; cat "$run_dir/styles/$s/eval.md"; echo
  for policy in keypoints keypoints_ddpm keypoints_mse random_chunk constant_velocity; do
    grep -E "Wasserstein|head at turn" "$run_dir/styles/$s/rollout_${policy}_heldout.txt" | sed "s/^/  $policy: /"
  done
  cat "$run_dir/styles/$s/modes.md"
done
log "report: $run_dir/report.md"
