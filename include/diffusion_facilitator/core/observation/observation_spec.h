// What a policy observes and what it predicts, in one record: the conditioning, the predicted joints, the
// observation history, the action chunk, the image and frame sizes and the plotting settings. The dataset
// builder writes it, the trainer carries it into the checkpoint, and wherever a checkpoint meets a dataset
// or a node the two specs are compared here (requireSame), so a mismatch is found in one place, naming the
// field, instead of as a shape error deep inside the network.
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"

namespace diffusion_facilitator {

template <typename Record>
class FieldTable;

class ConfigNode;

// The observation a policy is conditioned on:
//   raw       the camera frame resized to image_size x image_size;
//   plotted   everyone's keypoints drawn on white (plotPeople), image_size x image_size;
//   keypoints everyone's BODY_25 keypoints as a feature vector (keypoint_features.h), embedded by an MLP.
enum class Conditioning { kRaw, kPlotted, kKeypoints };
std::string conditioningName(Conditioning conditioning);  // "raw", "plotted", "keypoints"
Conditioning parseConditioning(const std::string& name);  // throws ConfigError
bool isImageConditioning(Conditioning conditioning);

// What the keypoints conditioning observes beside everyone's keypoints (discussion_context.h):
//   none    nothing;
//   oracle  the discussion's state read from a simulated session's speaking_timeline (who holds the floor,
//           the silence so far, how much each participant has spoken): an upper bound for experiments, which
//           no live camera or real recording can give.
enum class DiscussionContext { kNone, kOracle };
std::string discussionContextName(DiscussionContext context);  // "none", "oracle"

// The upper-body joints the package predicts by default: Nose, Neck, shoulders, elbows, wrists, eyes, ears.
std::vector<int> defaultFacilitatorJoints();

struct ObservationSpec {
  Conditioning conditioning = Conditioning::kKeypoints;
  std::vector<int> joints = defaultFacilitatorJoints();  // BODY_25 indices of the predicted joints
  int history = 2;                                       // To: observed frames, the newest and history-1 earlier ones
  int history_stride = 3;                                // frames between two observed frames (3 = 0.1 s at 29.97 fps)
  int horizon = 30;                                      // H: predicted future frames (30 = 1.0 s)
  int execute_steps = 8;                 // k: steps of a chunk executed before the next decision (receding horizon)
  int image_size = 64;                   // raw / plotted: observation images are image_size x image_size
  int max_people = 6;                    // keypoints: person slots (the facilitator first, then the others)
  DiscussionContext discussion_context = DiscussionContext::kNone;  // keypoints: the discussion's state beside them
  int frame_width = kDefaultFrameWidth;  // the equirectangular frame the keypoints are in
  int frame_height = kDefaultFrameHeight;
  double fps = 29.97;
  double min_confidence = 0.05;  // a keypoint below it is missing (targets, features and plots alike)
  int plot_limb_thickness = 1;
  int plot_joint_radius = 1;

  int actionDim() const { return 2 * horizon * static_cast<int>(joints.size()); }
  // Frames one decision looks back: (history - 1) * history_stride.
  int lookbackFrames() const { return (history - 1) * history_stride; }
  PosePlotOptions plotOptions() const;

  // The `dataset:` keys of the spec (conditioning, joints, history, history_stride, horizon, execute_steps,
  // image_size, max_people, discussion_context, min_confidence, plot_limb_thickness, plot_joint_radius); frame size and fps come
  // from the session. Other keys of the section are the caller's to check.
  static ObservationSpec fromConfig(const ConfigNode& section);
  static const std::vector<std::string>& configKeys();
  // The spec's configuration keys, declared once: fromConfig and configKeys come from it.
  static const FieldTable<ObservationSpec>& configFields();
  YAML::Node toYaml() const;
  // Throws FormatError naming `source` for a missing or malformed field.
  static ObservationSpec fromYaml(const YAML::Node& node, const std::string& source);
  // Throws ConfigError naming the first field that differs, with both values and both sources
  // ("checkpoint runs/a: horizon 30, dataset b.h5: horizon 16").
  void requireSame(const ObservationSpec& other, const std::string& this_name, const std::string& other_name) const;
  // Throws ConfigError for values no policy can use (history < 1, an empty joint set, ...).
  void validate() const;
};

}  // namespace diffusion_facilitator
