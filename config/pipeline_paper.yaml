# The paper's size (about 90,000 frames, 100 epochs): scripts/run-experiment.sh with
#   DF_PIPELINE_CONFIG=config/pipeline_paper.yaml DF_RUN_DIR=runs/paper bash scripts/run-experiment.sh
# Part 2's three styles of three training sessions of 334 s are 90,100 frames, as the paper's three styles of
# three sessions were about 90,000. Not run on the 2-core VM: from the measured rates of the default run (about
# 0.1 s a training step of 32 for every conditioning of the compact model, one thread), each model's
# 100 epochs take about 2 h, so the whole run takes about 12 h there, two models at a time (docs/experiment.md).
session:
  style: teacher
  seconds: 1000
  seed: 1
dataset:
  block_frames: 300       # 10 s blocks
train:
  epochs: 100
  max_steps_per_epoch: 0  # every batch
  learning_rate: 0.001
  attention_dim: 128
  heads: 4
  feedforward_dim: 128
  threads: 1
evaluate:
  max_samples: 600
  samples: 20
styles:
  names: [teacher, musician, music_teacher]
  train_sessions: 3
  train_seconds: 334
  heldout_seconds: 600
  validation_seconds: 300
  seed: 11
  epochs: 100
  max_steps_per_epoch: 0
  learning_rate: 0.001
  best_epoch: none
  eval_samples: 600
  samples: 20
modes:
  sessions: 10
  seconds: 300
  invite_pause_prob: 0.8
