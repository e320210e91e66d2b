# Offline learning: dataset building (build_dataset), model and training (train_policy), evaluation
# (evaluate_policy). Every tool takes --config FILE and --set section.key=value overrides.
dataset:
  conditioning: plotted        # plotted | raw
  joints: [0, 1, 2, 3, 4, 5, 6, 7, 15, 16, 17, 18]  # BODY_25: nose, neck, shoulders, elbows, wrists, eyes, ears
  observation_size: 128
  action_source: keypoints     # keypoints (as an estimator gives them) | ground_truth (simulated sessions)
  min_confidence: 0.05
  block_frames: 300            # 10 s blocks for the 80/20 time split
  eval_fraction: 0.2
  seed: 0
  compression: 1               # deflate level of the image chunks, 0-9
  max_frames: 0                # 0 = whole session
  skip_missing_facilitator: true

model:
  kind: diffusion              # diffusion | mse (the regression baseline on the same backbone)
  image_size: 128              # overridden by the dataset's observation size
  encoder_stem_channels: 16
  encoder_channels: [32, 64, 128]
  # Pearce et al.'s reference denoiser sizes (about 18 M parameters). For real time on a 2-core CPU use
  # the compact size of docs/learning.md (attention_dim: 128, heads: 4, feedforward_dim: 128).
  embed_dim: 128
  token_dim: 64
  blocks: 4
  heads: 16
  attention_dim: 1024
  feedforward_dim: 256
  diffusion_steps: 50          # T
  beta_first: 0.0001
  beta_last: 0.02
  extra_steps: 8               # Diffusion-X M

training:
  epochs: 100
  batch_size: 32
  learning_rate: 0.0001
  cosine_decay: true
  seed: 0
  device: cpu                  # cpu | cuda | cuda:N (needs a CUDA-enabled libtorch)
  threads: 0                   # 0 = OMP_NUM_THREADS
  max_steps_per_epoch: 0       # 0 = the whole training split
  epochs_this_run: 0           # stop after this many epochs (0 = all); continue with --resume
  progress_interval_s: 0.5

evaluation:
  max_rows: 0                  # 0 = every held-out row
  seed: 0                      # sampling noise
  device: cpu
  threads: 0
