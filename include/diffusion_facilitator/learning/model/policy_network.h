// The whole trainable model: an observation encoder (the CNN for raw / plotted image histories, or nothing
// for the keypoints feature vector, which the denoiser's observation MLP embeds directly: Pearce et al.'s
// low-dimensional path) and the transformer backbone, as a diffusion policy (the backbone predicts noise)
// or as the MSE-regression baseline (the same backbone fed a zero action and t = 0, regressing the action
// chunk itself). Actions here are normalised chunks (see ActionNormalization).
#pragma once

#include <string>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/pimpl.h>

#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/learning/diffusion/noise_schedule.h"
#include "diffusion_facilitator/learning/diffusion/sampler.h"
#include "diffusion_facilitator/learning/model/action_transform.h"
#include "diffusion_facilitator/learning/model/image_encoder.h"
#include "diffusion_facilitator/learning/model/speaking_state_label.h"
#include "diffusion_facilitator/learning/model/transformer_denoiser.h"

namespace diffusion_facilitator {

class ConfigNode;

enum class PolicyKind { kDiffusion, kMse };
std::string policyKindName(PolicyKind kind);  // "diffusion", "mse"
PolicyKind parsePolicyKind(const std::string& name);

struct PolicyNetworkConfig {
  PolicyKind kind = PolicyKind::kDiffusion;
  ImageEncoderOptions encoder;  // sizes from `model:`; image_size and in_channels from the spec
  int64_t embed_dim = 128, token_dim = 64, blocks = 4, heads = 16, attention_dim = 1024, feedforward_dim = 256;
  std::string schedule = "linear";  // linear (the paper's) | squared_cosine
  int diffusion_steps = 50;
  double beta_first = 1e-4, beta_last = 0.02, max_beta = 0.999;
  SamplerOptions sampler;  // Diffusion-X T = 50, M = 8 by default
  // What the denoiser predicts: the noise (epsilon, Pearce et al.) or the clean chunk (sample). The
  // samplers always receive noise; a sample prediction is converted, eps = (a_t - sqrt(ab) a_0) / sqrt(1 - ab).
  std::string prediction = "epsilon";
  // An ablation: the observation is replaced by zeros in training and at run time, so the model can only
  // learn the marginal distribution of the actions. A policy that beats it uses what it sees.
  bool blind = false;
  // Classifier-free guidance (Ho and Salimans, 2022). condition_dropout: the share of training rows whose
  // observation features are replaced by zeros (as `blind` does for all of them), so that one network
  // learns the conditional and the unconditional noise. guidance_scale w: at sampling, each call's output
  // is out(null) + w (out(observation) - out(null)), two network calls a step; w = 1 is the plain
  // conditional model (one call), w > 1 weights actions by how much more likely the observation makes them
  // than they are overall, which is what a behaviour that is rare overall and follows the scene needs.
  // guidance_scale other than 1 needs a diffusion network trained with condition_dropout > 0.
  double condition_dropout = 0.0;
  double guidance_scale = 1.0;
  bool guided() const { return guidance_scale != 1.0; }
  // ConfigError naming `where` for a guidance_scale the network cannot honour (guidance on an MSE or blind
  // model, or on one trained without condition_dropout) and for condition_dropout on an MSE model. Checked
  // when the configuration is read and when a caller overrides the scale of a trained checkpoint.
  void checkGuidance(const std::string& where) const;
  // What the keypoints conditioning's observation MLP takes. raw: the feature vector as stored (its values
  // differ in scale by orders of magnitude; a joint's motion over the history is a difference of a few
  // hundredths between two nearly equal entries). standardized_motion: the newest frame's features, then
  // each older frame's difference from the frame after it (the motion), every entry standardised with the
  // training split's mean and std (the network's input_mean / input_std buffers, set by the trainer).
  std::string keypoint_inputs = "raw";
  // How the standardised action chunk z = (a - mean) / std is shown to the network. none: z itself. asinh:
  // asinh(z), inverted by sinh at sampling. The facilitator's motion is heavy-tailed (still most of the time,
  // a reach now and then at 5-10 std), and clip_sample cuts every step's predicted chunk at +-clip_sample:
  // at 3, z beyond 3 (a reach's 1 s offset) cannot be sampled at all; asinh(z) reaches 3 only at z = 10, and
  // the network models the tail in a range it can fit (symlog-like companding, as DreamerV3 does).
  ActionTransform action_transform = ActionTransform::kNone;
  // > 0: an auxiliary head (one linear layer on the observation token the denoiser attends to) is trained
  // to tell the speaking state of each training frame (silence; the facilitator's invitation within the next
  // second: speaking_state_labels.h), its binary cross-entropy added to the loss with this weight. The
  // probe of docs/experiment.md found that state in the participants' keypoints, and the policies did not
  // act on it: the head makes the token carry it. Needs simulated training sessions; unused at inference.
  double auxiliary_weight = 0.0;
  // Diffusion only. true: the policy decides whether to invite before it draws the chunk. A decision head (one
  // linear layer on the observation token) learns the invitation-coming label (speaking_state_labels.h) by
  // its own cross-entropy, unweighted so its probability is the rate at which the human invites in that
  // state; the denoiser is told the decision (invitation_decision_input), the label itself while training
  // (teacher forcing). At sampling the decision is drawn first, from the head's
  // probability, and the chunk is conditioned on it. Why: every earlier policy, the oracle's included, spread
  // its samples over reaching and resting alike at an invitation and elsewhere (docs/experiment.md); told the
  // mode, the denoiser only has to draw the reach. Simulated training sessions only; libtorch inference only.
  bool invitation_decision = false;
  // With invitation_decision: how the denoiser is told the decision. added: a learned invitation embedding
  // (zero at the start) added to the observation token where the decision is to invite. token: its own
  // attention token, one of two learned vectors (wait, invite; drawn N(0, 1) at the start), after the
  // observation token. Why token: added, both policies of docs/experiment.md reached at the same moments when
  // forced to invite as when the decision was drawn; the embedding had grown to norm 1.2-1.3 beside an
  // observation token of about 35, so the denoiser saw next to nothing of it. A token of its own is as large
  // as the others from the first step. The default is added, which checkpoints made before the setting mean.
  // Unused without invitation_decision.
  std::string invitation_decision_input = "added";
  // With invitation_decision: the label's lead, in seconds: a row's decision is "invite" when the human's
  // invitation begins within this time after it. 1 s (the auxiliary head's label, and the default for
  // checkpoints made before the setting) spans the chunk; the decision is drawn again at every control moment
  // (every execute_steps frames), so a label over 1 s asks for "invite" at about four decisions in a row, and
  // each invite chunk starts its reach anywhere in the next second, mostly after the steps executed. The
  // executed steps' time (8 frames: 0.27 s) makes the decision the reach's onset now. When the auxiliary
  // head is on as well, it learns the invitation label of this lead too.
  double invitation_decision_lead_s = kInvitationLeadSeconds;
  // The invitation label's lead the heads learn: the decision's when there is one, else the auxiliary's 1 s.
  double invitationLabelLead() const { return invitation_decision ? invitation_decision_lead_s : kInvitationLeadSeconds; }
  bool decisionHasToken() const { return invitation_decision && invitation_decision_input == "token"; }
  // Diffusion only. true: a mean head (an MLP on the observation token) regresses the chunk's conditional
  // mean, and the diffusion models only the residual from that mean, which is added back at sampling. Why: a head turn
  // toward a new speaker goes to one side or the other, and a denoiser that spreads its samples over every
  // direction the training head turned averages the choice away (docs/experiment.md found no diffusion
  // policy's head following the speaker, while the MSE model's did); the mean keeps the direction, the
  // residual the spread around it. Both losses are summed; the residual's target uses the mean without its
  // gradient, so the mean is fitted by its own loss only.
  bool mean_residual = false;
  // Which joints the mean takes: all, or head (nose, eyes, ears: body_parts.h). head: the arms' chunk is
  // diffused whole, as without the mean, so a reach keeps the diffusion's spread; only the head's turn, the
  // choice of a side that the spread averages away, is regressed. With all, the mean policy's wrist rested
  // in 80-99% of the closed loop's frames (docs/experiment.md, "A mean for the head").
  std::string mean_residual_joints = "all";
  // With mean_residual: true keeps the mean's loss out of the shared observation embedding (the mean head
  // reads the token without its gradient), so only the diffusion shapes it. Why: with the mean's sampling
  // factor at 0 a lag + mean network was still 0.5 px worse at best of 20 than the lag alone; detached, it equals
  // the lag alone (docs/experiment.md, "The head's mean learned on the lagged rows only, and on a detached
  // token"): training the mean changed what the diffusion sees.
  bool mean_detached = false;
  // With mean_residual: what the mean head reads. token: the observation token the denoiser attends to (the
  // shared embedding). features: the observation features (the keypoints vector as keypoint_inputs gives it;
  // for an image conditioning the encoder's features without their gradient), through the head's own two
  // hidden layers: the mean gets its own encoder, and its loss never reaches what the diffusion sees. Why:
  // attached to the token, the mean made the closed-loop head follow the speaker and cost the open loop;
  // detached from it, it cost nothing and followed little (docs/experiment.md, "The head's mean learned on
  // the lagged rows only, and on a detached token"): this keeps the shaping out of the shared embedding and
  // gives the mean an encoder it can shape. features with mean_detached is refused (it is detached already).
  std::string mean_input = "token";
  // With mean_residual: dropout (Srivastava et al.) on the mean head's input and hidden activations while
  // training; none at inference. Why: with its own encoder the head's mean was 1.1-1.6 px nearer the human's
  // 1 s future than without it on rows it trained on, and 1.0-2.0 px farther on held-out rows, lagged or not
  // (docs/experiment.md, "The head's mean on its own encoder"): it overfits the training sessions.
  double mean_dropout = 0.0;
  bool meanReadsFeatures() const { return mean_residual && mean_input == "features"; }
  // With mean_residual: the factor on the mean added back at sampling (1: the model as trained; 0: the
  // residual alone). Set at load time (PolicyLoadOptions::mean_scale), not read from `model:` nor saved: the
  // mean head is trained the same whatever it is. Why: a regressed mean that is confidently wrong moves every
  // sample alike, and the head's mean made the closed-loop head follow the speaker while costing the open
  // loop's best and mean of 20 (docs/experiment.md, "Which ingredient does what"); a factor below 1 shrinks
  // it toward no motion and keeps its sign, the side to turn to.
  double mean_scale = 1.0;

  // Derived from the observation spec (configureFor), not configured.
  int64_t action_dim = 0;
  int64_t action_tokens = 1;      // one denoiser token per chunk step (the spec's horizon)
  int64_t keypoint_features = 0;  // > 0: keypoints conditioning, no image encoder
  int64_t keypoint_history = 1;   // frames behind keypoint_features
  int64_t keypoint_context = 0;   // of keypoint_features, the last ones: the discussion context (not per frame)
  // mean_residual_joints head: 1 at the chunk entries of head joints, 0 elsewhere ([action_dim]); empty: all.
  std::vector<float> mean_entries;

  // Reads the `model:` section; unknown keys are errors. Call configureFor() before building a network.
  static PolicyNetworkConfig fromConfig(const ConfigNode& model);
  void configureFor(const ObservationSpec& spec);
  // The configured keys only (what fromConfig reads back).
  std::string toYaml() const;
  NoiseSchedule makeSchedule() const;
};

// The terms loss() sums, read without their gradient: what a validation report splits the loss into.
struct LossParts {
  double chunk = 0.0;      // the diffusion's noise (or sample) error, or the MSE model's chunk error
  double mean_head = 0.0;  // mean_residual's mean head (0 without one)
  double auxiliary = 0.0;  // the auxiliary head's weighted cross-entropy (0 without one)
  double decision = 0.0;   // invitation_decision's head, its cross-entropy (0 without one)
  double total() const { return chunk + mean_head + auxiliary + decision; }
};

class PolicyNetworkImpl : public torch::nn::Module {
 public:
  explicit PolicyNetworkImpl(const PolicyNetworkConfig& config);

  // uint8 [B, history, S, S, 3] BGR (as stored, newest first) -> float [B, 3 * history, S, S] in [-1, 1].
  static torch::Tensor prepareImages(const torch::Tensor& images_uint8);
  // Observation features [B, F]: the CNN's for images [B, C, S, S]; for keypoints [B, F], the vector as
  // keypoint_inputs says (standardized_motion: keypointMotion, standardised).
  torch::Tensor encode(const torch::Tensor& observation);
  // keypoint_inputs standardized_motion only. The newest frame's features, then the differences between
  // consecutive frames of the history (newest first), before standardisation: [B, F] -> [B, F].
  torch::Tensor keypointMotion(const torch::Tensor& features) const;
  bool standardizesInputs() const { return input_mean_.defined(); }
  // The statistics of keypointMotion over the training split, [F] each; an entry whose std is below 1e-6 (a
  // feature that never changes, such as an empty person slot) gets std 1. Throws InputError on a wrong size
  // or a non-finite entry, ConfigError when this network does not standardise its inputs.
  void setInputStatistics(const torch::Tensor& mean, const torch::Tensor& std);

  // Training loss on a batch: observation (prepared images or keypoint features), actions [B, D]
  // normalised, mask [B, D] (1 = valid). Diffusion: masked MSE between drawn and predicted noise with t
  // uniform in 1..T, and with condition_dropout > 0 that share of rows (drawn anew each call) seen with the
  // null observation; MSE: masked MSE of the action. Rows with no valid entry contribute nothing.
  // With auxiliary_weight > 0, `labels` [B, kSpeakingStateLabels] (0 / 1) adds the auxiliary head's
  // binary cross-entropy times auxiliary_weight, on the observation as seen (before condition_dropout), each
  // label's positives weighted by `positive_weight` [kSpeakingStateLabels] when given (a rare label's
  // negatives over positives, so the head does not learn to say no). Labels are required then and ignored
  // otherwise. With mean_residual, `mean_rows` [B] (1 / 0), when given, keeps the mean head's loss to the rows
  // marked 1 (TrainerOptions::mean_loss_rows); the diffusion loss still counts every row. `parts`, when given,
  // receives the terms.
  torch::Tensor loss(const torch::Tensor& observation, const torch::Tensor& actions, const torch::Tensor& mask,
                     const torch::Tensor& labels = {}, const torch::Tensor& positive_weight = {},
                     const torch::Tensor& mean_rows = {}, LossParts* parts = nullptr);
  // The auxiliary head's logits [B, kSpeakingStateLabels]. Throws c10::Error for a network without the head.
  torch::Tensor auxiliaryLogits(const torch::Tensor& observation);
  // mean_residual only: the mean head's estimate of the chunk's conditional mean [B, D] for what the head
  // reads (mean_input): observation tokens [B, token_dim] (embedded), or observation features [B, F]
  // (encode()'s output; read without their gradient); 0 at the entries mean_residual_joints leaves out.
  // Throws c10::Error for a network without the head.
  torch::Tensor conditionalMean(const torch::Tensor& input);
  // The mean head: Linear token_dim -> feedforward_dim, exact GELU, Linear -> action_dim; with mean_input
  // features, Linear F -> feedforward_dim, GELU, Linear -> feedforward_dim, GELU, Linear -> action_dim.
  // Empty without mean_residual. For EigenDenoiser, which copies its weights.
  torch::nn::Sequential meanHead() const { return mean_head_; }

  // invitation_decision only: the decision head's probability [B] that the invitation begins within the
  // next second. Throws c10::Error for a network without the head.
  torch::Tensor invitationProbability(const torch::Tensor& observation);

  // Normalised actions [B, D]. Diffusion: the configured sampler from `initial` noise [B, D] with
  // `step_noise` (both may come from a seeded generator), plus the mean head's output with mean_residual;
  // MSE: the regression output (noise unused).
  // A guided network (config().guided()) combines each call on the observation with one on the null
  // observation: two calls a step. With invitation_decision, row b invites when decision_uniform[b] (a
  // uniform draw in [0, 1), [B], required then and ignored otherwise) is below invitationProbability.
  torch::Tensor predict(const torch::Tensor& observation, const torch::Tensor& initial, const StepNoise& step_noise,
                        const torch::Tensor& decision_uniform = {});
  int networkCalls() const;

  const PolicyNetworkConfig& config() const { return config_; }
  const NoiseSchedule& schedule() const { return schedule_; }
  TransformerDenoiser denoiser() { return denoiser_; }

 private:
  // The backbone on a zero action at t = 0 [B, D]: the MSE model's prediction.
  torch::Tensor regressedChunk(const torch::Tensor& token);
  // The decision `invite` ([B], 1 to invite, 0 not) given to the denoiser: with invitation_decision_input
  // added, `token` gains the invitation embedding; with token, the decision's own token [B, token_dim] is
  // returned (undefined otherwise), which forwardEmbedded attends to beside the observation.
  torch::Tensor tellDecision(torch::Tensor& token, const torch::Tensor& invite) const;

  PolicyNetworkConfig config_;
  NoiseSchedule schedule_;
  ImageEncoder encoder_{nullptr};
  TransformerDenoiser denoiser_{nullptr};
  torch::nn::Linear auxiliary_{nullptr};      // auxiliary_weight > 0 only
  torch::nn::Sequential mean_head_{nullptr};  // mean_residual only
  torch::nn::Linear decision_{nullptr};       // invitation_decision only
  torch::Tensor invite_embedding_;            // invitation_decision_input added: [token_dim]
  torch::Tensor decision_tokens_;             // invitation_decision_input token: [2, token_dim] (wait, invite)
  torch::Tensor input_mean_, input_std_;  // standardized_motion only (saved with the weights)
  torch::Tensor mean_entries_;            // [D], mean_residual_joints head only (a buffer)
};
TORCH_MODULE(PolicyNetwork);

}  // namespace diffusion_facilitator
