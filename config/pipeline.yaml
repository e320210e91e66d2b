# The main job (scripts/main.sh -> scripts/run-experiment.sh): the paper's experiment at the default size,
# about 40 minutes on 2 cores after the build (the measured time is in docs/experiment.md). Raise the numbers
# for a larger run; config/pipeline_paper.yaml is the paper's size.
#
# The parts to run: conditionings (part 1) and styles (part 2).
parts: [conditionings, styles]
#
# Part 1, the conditionings: one session with rendered frames, a diffusion policy per conditioning
# (keypoints, plotted, raw) and the MSE model on keypoints, scored on its held-out time blocks and in the
# closed loop on a held-out session of seed + 1000.
session:
  style: teacher          # teacher | musician | music_teacher
  seconds: 120
  seed: 1
dataset:
  # 3 s blocks: the 120 s session then holds out 8 of 40 blocks, so the bootstrap intervals are not degenerate.
  block_frames: 90
train:
  epochs: 12
  max_steps_per_epoch: 0  # 0: every batch of the training split
  learning_rate: 0.002
  # The compact denoiser (0.86 M parameters) that runs in real time on a CPU, for every model here; the
  # reference size is attention_dim 1024, heads 16, feedforward_dim 256 (config/learning.yaml). The image
  # conditionings use the small encoder of config/learning.yaml (64x64 images, 16-32-64 channels).
  attention_dim: 128
  heads: 4
  feedforward_dim: 128
  threads: 1
evaluate:
  max_samples: 100
  samples: 5              # K, for mean- and best-of-K
# Part 2, per style: training sessions of seeds seed, seed + 1, ... (one dataset of them all) and a held-out
# session of seed + 1000 (another discussion, other bodies), keypoints conditioning; the diffusion policy and
# the MSE model, evaluated on the held-out session (open loop, K samples) and in the closed loop beside the
# random-chunk and constant-velocity controls. A validation session of seed + 7000 is the training's loss
# probe (training.validation_rows), so that nothing the run scores selects anything.
styles:
  names: [teacher, musician, music_teacher]
  train_sessions: 3
  train_seconds: 120      # each
  heldout_seconds: 180
  validation_seconds: 180
  seed: 11
  # 16, not 8: twice the steps took best of 20 at 1 s from 5.87 to 5.47 px (teacher; docs/learning.md, section 2).
  epochs: 16
  max_steps_per_epoch: 0  # 0: every batch of the training split
  learning_rate: 0.002
  # training.best_epoch for both models, on the validation session's probe: none (the last epoch) |
  # network (the epoch of the lowest validation loss; docs/experiment.md, "Early stopping in the default run").
  best_epoch: none
  eval_samples: 100
  samples: 20             # K
# Part 2's mode coverage at invitations (evaluate_modes): held-out sessions of seed + 2000 with a raised
# invitation rate (the share of pauses that nobody breaks; 0.2 in the training sessions), each invitation
# with its four counterfactual copies.
modes:
  sessions: 2
  seconds: 240
  invite_pause_prob: 0.8
