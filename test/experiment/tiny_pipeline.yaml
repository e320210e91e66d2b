# The main job (scripts/run-experiment.sh) at a size that runs in about two minutes on 2 cores: every step of
# both parts, one style, tiny models and sessions; training.best_epoch network exercises the validation
# session. Its numbers mean nothing. Used by run_main_job_smoke.sh (ctest experiment_main_job_smoke).
parts: [conditionings, styles]
session:
  style: teacher
  seconds: 12
  seed: 1
dataset:
  block_frames: 60
train:
  epochs: 1
  max_steps_per_epoch: 3
  learning_rate: 0.002
  attention_dim: 32
  heads: 2
  feedforward_dim: 32
  threads: 1
evaluate:
  max_samples: 4
  samples: 2
styles:
  names: [teacher]
  train_sessions: 1
  train_seconds: 20
  heldout_seconds: 30
  validation_seconds: 20
  seed: 11
  epochs: 2
  max_steps_per_epoch: 3
  learning_rate: 0.002
  best_epoch: network
  eval_samples: 4
  samples: 2
modes:
  sessions: 1
  seconds: 40
  invite_pause_prob: 0.8
