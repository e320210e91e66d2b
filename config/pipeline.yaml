# The main job (scripts/main.sh -> scripts/run-experiment.sh): the paper's experiment in miniature.
# Simulate a session, build a dataset per conditioning (keypoints, plotted keypoints, raw frames), train a
# diffusion policy on each, and evaluate them beside predict-no-motion on the held-out blocks.
# Sized to finish in about 10 minutes on 2 cores; raise the numbers for a real run (the paper used about
# 90,000 frames and 100 epochs; see docs/learning.md).
session:
  style: teacher          # teacher | musician | music_teacher
  seconds: 60
  seed: 1
dataset:
  # 3 s blocks: the 60 s session then holds out 4 of 20 blocks, so the bootstrap intervals are not degenerate.
  block_frames: 90
train:
  epochs: 2
  max_steps_per_epoch: 40
  learning_rate: 0.001
  # The compact denoiser (0.86 M parameters) that runs in real time on a CPU; the reference size is
  # attention_dim 1024, heads 16, feedforward_dim 256 (config/learning.yaml).
  attention_dim: 128
  heads: 4
  feedforward_dim: 128
  threads: 1
evaluate:
  max_samples: 100
  samples: 5              # K, for mean- and best-of-K
