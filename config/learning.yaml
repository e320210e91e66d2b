# Offline learning: dataset building (build_dataset), model and training (train_policy), evaluation
# (evaluate_policy). Every tool takes --config FILE and --set section.key=value overrides.
dataset:
  # The observation spec (core/policy/observation_spec.h): written into the dataset and the checkpoint.
  conditioning: keypoints      # keypoints | plotted | raw
  joints: [0, 1, 2, 3, 4, 5, 6, 7, 15, 16, 17, 18]  # BODY_25: nose, neck, shoulders, elbows, wrists, eyes, ears
  history: 2                   # observed frames (To)
  history_stride: 3            # frames between them (0.1 s)
  horizon: 30                  # predicted frames per chunk (H; 1.0 s)
  execute_steps: 8             # chunk steps executed before the next decision (receding horizon)
  image_size: 64               # raw / plotted observation images
  max_people: 6                # keypoints: person slots
  # keypoints: the discussion's state beside them. none | oracle (read from a simulated session's
  # speaking_timeline: an upper bound for experiments, no robot has it; core/observation/discussion_context.h)
  discussion_context: none
  min_confidence: 0.05
  plot_limb_thickness: 1
  plot_joint_radius: 1
  # Targets.
  action_source: keypoints     # keypoints (as an estimator gives them) | ground_truth (simulated) | smoothed
  smoothing_sigma_frames: 2.0  # smoothed: Gaussian of a zero-lag smoother
  max_step_px: 60              # a joint moving further per frame is an estimator failure, masked (0: off)
  max_gap_frames: 5
  # Split and storage.
  block_frames: 300            # 10 s blocks for the time split
  eval_fraction: 0.2           # 1: the whole session is held out (a test session)
  seed: 0
  compression: 1               # deflate level of the image chunks, 0-9
  max_frames: 0                # 0 = whole session

model:
  kind: diffusion              # diffusion | mse (the regression baseline on the same backbone)
  encoder_stem_channels: 16    # image conditionings only
  encoder_channels: [16, 32, 64]
  encoder_pooling: flatten     # average | flatten | spatial_softmax
  # Pearce et al.'s reference denoiser sizes (about 18 M parameters). For real time on a 2-core CPU use
  # the compact size of docs/learning.md (attention_dim: 128, heads: 4, feedforward_dim: 128).
  embed_dim: 128
  token_dim: 64
  blocks: 4
  heads: 16
  attention_dim: 1024
  feedforward_dim: 256
  # Denoising: the paper's is schedule linear, prediction epsilon, clip_sample 0. On action chunks a
  # squared-cosine schedule (alpha-bar_T near 0, so sampling from N(0, I) starts where training ended) with
  # x0 clipped is kept. Predicting the noise, not the clean chunk: Diffusion-X's M extra steps at t = 1
  # repeat the network's map there, which for a clean-chunk prediction compounds its error (samples twice as
  # spread as the data's) and for a noise prediction is a small correction (docs/learning.md, section 2).
  schedule: squared_cosine     # linear (alpha-bar_T = 0.60) | squared_cosine
  diffusion_steps: 50          # T
  beta_first: 0.0001           # linear
  beta_last: 0.02
  max_beta: 0.999              # squared_cosine
  sampler: diffusion_x         # diffusion_x | ddpm | ddim
  extra_steps: 8               # Diffusion-X M
  ddim_steps: 10               # ddim: S
  ddim_eta: 0.0
  clip_sample: 3               # > 0: clip the predicted x0 to +-clip_sample (normalised units)
  prediction: epsilon          # epsilon (the noise) | sample (the clean chunk)
  # Keypoints conditioning: raw (the stored features) | standardized_motion (the newest frame and the motion
  # between history frames, standardised with the training split's statistics). Raw, the diffusion policy
  # ignored what it saw (the shuffled-observation control did not change its error).
  keypoint_inputs: standardized_motion
  # How the standardised chunk z is shown to the network: none (z) | asinh (asinh(z), back by sinh). 2% of
  # the chunk entries lie beyond 3 std (a wrist's reach: 3.4%, up to 7.6 std), which clip_sample 3 cannot
  # sample under none; asinh reaches 3 at z = 10 (docs/learning.md, section 2).
  action_transform: none
  # > 0: an auxiliary head on the observation token learns each training frame's speaking state (silence; the
  # facilitator's invitation within 1 s), its cross-entropy added to the loss with this weight, so the token
  # carries the cue the invitation reach follows (docs/learning.md, section 2). Simulated sessions only.
  auxiliary_weight: 0
  # true: the policy decides whether to invite (a head on the observation token, the invitation within 1 s as
  # its label) before it draws the chunk, which is conditioned on the decision (docs/learning.md, section 2).
  # Diffusion only, simulated training sessions only, libtorch inference only.
  invitation_decision: false
  # How the denoiser is told the decision: token (its own attention token) | added (an embedding added to the
  # observation token; the denoiser ignored it: docs/experiment.md). Unused without invitation_decision.
  invitation_decision_input: token
  # The decision's label: an invitation begins within this many seconds (1: the auxiliary head's label; the
  # executed steps' 0.27 s makes it the reach's onset now: docs/experiment.md, "The decision on its own token").
  invitation_decision_lead_s: 1.0
  # true: a mean head (an MLP on the observation token) regresses the chunk's conditional mean, and the
  # diffusion models only the residual from it, added back at sampling: the mean keeps a choice's direction
  # (where the head turns at a new speaker) that samples spread over every direction can average away
  # (docs/learning.md, section 2). Diffusion only.
  mean_residual: false
  mean_residual_joints: all    # all | head (nose, eyes, ears; the arms' chunk diffused whole, as without the mean)
  mean_detached: false         # true: the mean's loss does not train the observation embedding the diffusion shares
  mean_input: token            # token (the embedding the diffusion attends to) | features (the head's own encoder of them)
  mean_dropout: 0              # dropout before each of the mean head's layers while training (0..0.9)
  blind: false                 # ablation: the observation replaced by zeros
  # Classifier-free guidance: train with this share of rows seen with the null (zero) observation, then
  # sample with out(null) + guidance_scale (out(observation) - out(null)), two network calls a step
  # (docs/learning.md, section 3). 0 and 1: off.
  condition_dropout: 0.0
  guidance_scale: 1.0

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
  # > 0: clip each step's gradient to this L2 norm (0 = off). On: the larger run's musician diffusion policy
  # diverged without it in its fourth epoch (docs/learning.md, section 3).
  max_grad_norm: 1
  # > 0: a moving average of the weights (at most this decay) is what the checkpoint holds. Off: with the
  # cosine decay to 0 it changed nothing measurable (docs/learning.md, section 3).
  ema_decay: 0
  # > 0: this fraction of the training rows, those whose 1 s chunk travels farthest (the rare reaches), is
  # listed oversample_moving_repeats times an epoch (0 = off; docs/experiment.md, "Oversampling the rows that move").
  oversample_moving_fraction: 0
  oversample_moving_repeats: 4
  oversample_moving_by: travel  # travel | unexplained_travel (beyond constant velocity: onsets and stops) | head_travel (the head joints only: turns toward a speaker)
  # > 1: the rows whose next second holds the start of the facilitator's invitation are listed this many times
  # an epoch (1 = off). Simulated sessions only: it reads their `invitations` (docs/learning.md, section 3).
  oversample_invitation_repeats: 1
  # > 0: this share of each batch's rows sees the facilitator still in its history, so a head turn toward a
  # new speaker must be read from the participants rather than carried on from its own motion (the human's
  # turn has begun in the history by 0.3 s). Keypoints conditioning only (docs/learning.md, section 2).
  own_motion_dropout: 0
  # > 0: this share of each batch's rows shows the facilitator 1 to facilitator_max_lag_frames frames late,
  # its target the human's future from that lagged pose, so the policy learns to catch up with a turn it has
  # not begun, as a robot must. Keypoints conditioning only (docs/learning.md, section 3).
  facilitator_lag_share: 0
  facilitator_max_lag_frames: 9
  # all | lagged: which rows train a model.mean_residual network's mean head. lagged: only the rows drawn
  # late (their target is the catch-up a robot needs); it needs facilitator_lag_share > 0 (docs/learning.md).
  mean_loss_rows: all
  # > 0: after every epoch, the loss on at most this many held-out rows (train_policy --held-out-dataset,
  # else the dataset's eval split) and on as many training rows, printed and kept in checkpoint.yaml; their
  # gap is the overfit (docs/learning.md, section 3). 0 = off. The training does not depend on it.
  validation_rows: 512
  # none | network | mean_head: the checkpoint serves the weights of the epoch with the lowest held-out probe
  # loss (of the whole network, or of a model.mean_input features mean head alone; its training weights are
  # the last epoch's) instead of the last epoch's (docs/learning.md, section 3). Needs validation_rows > 0.
  best_epoch: none
  progress_interval_s: 0.5

evaluation:
  split: eval                  # eval (the held-out blocks) | all (a dataset of a held-out session)
  max_samples: 0               # 0 = every held-out sample; else an even spread
  samples: 20                  # K, for mean-of-K, best-of-K and diversity
  horizons_s: [0.5, 1.0]
  bootstrap_resamples: 2000
  seed: 0                      # sampling noise
  device: cpu
  threads: 0
  inference: auto              # auto (the Eigen denoiser on the CPU where it applies) | eigen | libtorch
  guidance_scale: -1           # classifier-free guidance w instead of the checkpoint's; -1 keeps it
  mean_scale: -1               # the factor on a model.mean_residual checkpoint's mean (0..1); -1 keeps 1
  # true: a control; every policy sees the observation of the row half the rows away (another moment, another
  # block), scored against the row's own future. A policy that uses what it sees gets worse.
  shuffled_observations: false
  # > 0: every row as a robot that lags this many frames behind the scene sees it (the training lag's
  # augmentation at a fixed lag): the facilitator shown that late, its target the catch-up to the human's future.
  facilitator_lag_frames: 0
