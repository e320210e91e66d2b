# Settings: an unknown key (in every tool that takes settings), a misspelled section, an empty override, a
# key given twice, a value of the wrong type or out of range, an unknown option, a number that is not one.
# Each is an error naming the key or option, before any work. Sourced by fault_injection.sh.

cfg="$work/settings"
mkdir -p "$cfg"
printf 'dataset:\n  conditioning: keypoints\nmodle:\n  blocks: 2\n' >"$cfg/misspelled_section.yaml"
printf 'dataset:\n  horizon: 8\n  horizon: 16\n' >"$cfg/duplicate_key.yaml"
printf 'closed_loop:\n  samples: 4\n  sampels: 2\n' >"$cfg/closed_loop_typo.yaml"
printf 'style: teacher\nduration_s: 2\nduraton_s: 3\n' >"$cfg/simulator_typo.yaml"

# Unknown keys, every tool that reads settings.
expect_error sim_unknown_key "bogus" "$bin/simulate_session" --out "$cfg/s1" --set bogus=1
expect_error sim_config_typo "duraton_s" "$bin/simulate_session" --out "$cfg/s2" --config "$cfg/simulator_typo.yaml"
expect_error dataset_unprefixed_key "conditioning" "$bin/build_dataset" --session "$session" --output "$cfg/d1.h5" --set conditioning=raw
expect_error dataset_unknown_key "bogus" "$bin/build_dataset" --session "$session" --output "$cfg/d2.h5" --set dataset.bogus=1
expect_error dataset_misspelled_section "modle" \
  "$bin/build_dataset" --session "$session" --output "$cfg/d3.h5" --config "$cfg/misspelled_section.yaml"
expect_error train_unknown_key "bogus" "$bin/train_policy" --dataset "$dataset" --checkpoint "$cfg/c1" --set training.bogus=1
expect_error train_misspelled_section "modle" "$bin/train_policy" --dataset "$dataset" --checkpoint "$cfg/c2" --config "$cfg/misspelled_section.yaml"
expect_error eval_unknown_key "bogus" "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" --output "$cfg/e1" --set evaluation.bogus=1
expect_error eval_misspelled_section "modle" \
  "$bin/evaluate_policy" --dataset "$dataset" --checkpoint "$checkpoint" --output "$cfg/e2" --config "$cfg/misspelled_section.yaml"
expect_error rollout_unknown_key "bogus" "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" --output "$cfg/r1" \
  --set closed_loop.bogus=1
expect_error rollout_config_typo "sampels" "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" --output "$cfg/r2" \
  --config "$cfg/closed_loop_typo.yaml"

# Overrides and files that do not say one thing.
expect_error sim_empty_override "duration_s" "$bin/simulate_session" --out "$cfg/s3" --set duration_s=
expect_error dataset_duplicate_key "horizon" "$bin/build_dataset" --session "$session" --output "$cfg/d4.h5" --config "$cfg/duplicate_key.yaml"
expect_error override_without_value "=" "$bin/train_policy" --dataset "$dataset" --checkpoint "$cfg/c3" --set training.epochs
expect_error sim_wrong_type "duration_s" "$bin/simulate_session" --out "$cfg/s4" --set duration_s=long
expect_error sim_out_of_range "duration_s" "$bin/simulate_session" --out "$cfg/s5" --set duration_s=-3
expect_error sim_nan_value "duration_s" "$bin/simulate_session" --out "$cfg/s6" --set duration_s=nan
expect_error dataset_bad_choice "conditioning" "$bin/build_dataset" --session "$session" --output "$cfg/d5.h5" --set dataset.conditioning=depth
expect_error train_zero_batch "batch_size" "$bin/train_policy" --dataset "$dataset" --checkpoint "$cfg/c4" --set training.batch_size=0
expect_error train_bad_lr "learning_rate" "$bin/train_policy" --dataset "$dataset" --checkpoint "$cfg/c5" --set training.learning_rate=-1
expect_error dataset_no_held_out_block "evaluation split" \
  "$bin/build_dataset" --session "$session" --output "$cfg/d9.h5" --set dataset.block_frames=1000
expect_error config_missing_file "no_such.yaml" "$bin/build_dataset" --session "$session" --output "$cfg/d6.h5" --config "$cfg/no_such.yaml"

# Options.
expect_error unknown_option "bogus" "$bin/build_dataset" --session "$session" --output "$cfg/d7.h5" --bogus
expect_error missing_required_option "session" "$bin/build_dataset" --output "$cfg/d8.h5"
expect_error sim_negative_sample_index "sample-index" "$bin/simulate_session" --out "$cfg/s7" --sample-png "$cfg/p.png" --sample-index -1
expect_error import_nan_azimuth "azimuth" "$bin/import_recording" --video "$work/outputs/rollout.avi" \
  --keypoints "$robot_session/keypoints" --out "$cfg/i1" --facilitator-azimuth nan
expect_error rollout_nan_seat "seat-azimuth" "$bin/rollout_policy" --checkpoint "$checkpoint" --session "$robot_session" \
  --output "$cfg/r3" --seat-azimuth-deg nan
expect_error stats_unknown_joint "joint" "$bin/session_stats" "$session" --joint RKnuckle
# --reach on a session without invitations says so; on one that records them it prints the three measures.
expect_success stats_reach_without_invitations "$bin/session_stats" "$session" --reach
expect_true stats_reach_says_none "session_stats --reach did not say that the session has no invitations" \
  grep -q "reach: no invitations" "$log_dir/stats_reach_without_invitations.out"
expect_success stats_reach_inviting_session_made "$bin/simulate_session" --out "$work/inviting" --keypoints-only \
  --set duration_s=120 --set seed=5 --set discussion.invite_pause_prob=0.8
expect_success stats_reach_with_invitations "$bin/session_stats" "$work/inviting" --reach
expect_true stats_reach_prints_the_lift "session_stats --reach printed no toward/control/lift line" \
  grep -Eq "reach: toward a candidate at [1-9][0-9]* invitations .*control moments .*; lift -?[0-9.]+ \[" \
  "$log_dir/stats_reach_with_invitations.out"
# score_auxiliary_head: refused for a checkpoint without the head and for an unknown split; on one trained with
# it (the fixture session is simulated, so it has the labels) it prints each label's AUC with its interval.
expect_error aux_head_absent "auxiliary_weight" "$bin/score_auxiliary_head" --checkpoint "$checkpoint" --dataset "$dataset"
expect_error aux_head_split "split" "$bin/score_auxiliary_head" --checkpoint "$checkpoint" --dataset "$dataset" --split some
expect_success aux_head_trained "$bin/train_policy" --dataset "$dataset" --checkpoint "$work/aux_checkpoint" --epochs 1 \
  "${tiny_model[@]}" --set model.auxiliary_weight=1
expect_success aux_head_scored "$bin/score_auxiliary_head" --checkpoint "$work/aux_checkpoint" --dataset "$dataset"
expect_true aux_head_prints_auc "score_auxiliary_head printed no AUC line for silence" \
  grep -Eq "silence +positives +[0-9.]+% +AUC [0-9.]+ \[" "$log_dir/aux_head_scored.out"
# The invitation decision (model.invitation_decision) is scored by the same tool, with its calibration.
expect_success decision_trained "$bin/train_policy" --dataset "$dataset" --checkpoint "$work/decision_checkpoint" \
  --epochs 1 "${tiny_model[@]}" --set model.invitation_decision=true
expect_success decision_scored "$bin/score_auxiliary_head" --checkpoint "$work/decision_checkpoint" --dataset "$dataset"
expect_true decision_prints_auc "score_auxiliary_head printed no line for the invitation decision" \
  grep -Eq "invitation decision, .*AUC .*mean probability [0-9.]+ where coming" "$log_dir/decision_scored.out"
# Its forced decision (rollout_policy --invitation-decision): an unknown value, or a checkpoint without the
# decision, is refused by name before anything is written.
expect_error decision_forced_unknown "drawn, shared, invite, wait" "$bin/rollout_policy" --checkpoint "$work/decision_checkpoint" \
  --session "$robot_session" --output "$work/forced_unknown" --invitation-decision always
expect_error decision_forced_without_decision "invitation_decision: true" "$bin/rollout_policy" \
  --checkpoint "$checkpoint" --session "$robot_session" --output "$work/forced_plain" --invitation-decision invite
expect_true decision_forced_refusals_write_nothing "a refused rollout left its output behind" \
  bash -c "[ ! -e '$work/forced_unknown' ] && [ ! -e '$work/forced_plain' ]"
expect_true settings_errors_write_nothing "a refused run left output behind" \
  bash -c "[ -z \"\$(ls '$cfg' | grep -Ev '\\.yaml\$')\" ]"

# The wrapper that runs any tool inside the devel space passes its arguments through.
expect_success devel_env_passes_arguments "$source_dir/scripts/with-devel-env.sh" "$devel_dir" train_policy --help
