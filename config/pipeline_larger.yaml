# A larger run than the default, about 50 minutes on the 2-core VM (17 minutes a style): part 2 only (the
# per-style comparison; part 1, the conditionings, is the default run's), with twice as many training
# sessions, each 1.5 times as long (3 times the frames), and 3 times the training steps:
#   DF_PIPELINE_CONFIG=config/pipeline_larger.yaml DF_RUN_DIR=runs/larger bash scripts/run-experiment.sh
# Its measured time is in docs/experiment.md. config/pipeline_paper.yaml is the paper's size.
parts: [styles]
session:
  style: teacher
  seconds: 120
  seed: 1
dataset:
  block_frames: 90
train:
  epochs: 12
  max_steps_per_epoch: 0
  learning_rate: 0.002
  attention_dim: 128
  heads: 4
  feedforward_dim: 128
  threads: 1
evaluate:
  max_samples: 100
  samples: 5
styles:
  names: [teacher, musician, music_teacher]
  train_sessions: 6
  train_seconds: 180
  heldout_seconds: 180
  validation_seconds: 180
  seed: 11
  epochs: 8
  max_steps_per_epoch: 0
  learning_rate: 0.002
  best_epoch: none
  eval_samples: 100
  samples: 20
modes:
  sessions: 2
  seconds: 240
  invite_pause_prob: 0.8
