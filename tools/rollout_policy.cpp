// rollout_policy: the closed loop offline, the robot in the facilitator's seat of a recorded or simulated
// session. For every frame the trained policy sees the session's participants plus its own generated
// facilitator (core/policy/closed_loop_rollout.h) and moves that facilitator; the result is a session
// folder like any other: the participants as recorded and the generated facilitator with role facilitator,
// so session_stats, build_dataset and the experiment read it as they read a human-facilitated session.
//   rollout_policy --checkpoint DIR --session DIR --output DIR [--video FILE.avi] [--seat-azimuth-deg A]
//                  [--reference HUMAN_SESSION] [--metrics FILE.csv] [--baseline NAME --dataset FILE.h5]
//                  [--config config/closed_loop.yaml] [--set closed_loop.key=value] [--overwrite]
// It prints the generated right wrist's Table II statistics, the robot's joint travel (the generated pose
// through the retargeter onto the URDF), how its head follows who takes the floor (head_contingency.h) and
// whether it reaches toward a quiet participant where the session's facilitator invited one
// (invitation_reach.h);
// with --reference (the same session with its human facilitator), the same of the human beside them and the
// Wasserstein-1 distance of the robot's and of no motion's wrist displacements to the human's, for a
// simulated reference also to the human's clean (ground-truth) motion. --metrics
// writes those figures as CSV (policy,who,metric,state,mean,low,high,count) for the experiment's report.
// --baseline drives the robot with a simple policy instead (a random training chunk, constant velocity or
// retrieval; core/evaluation/baseline_policies.h), starting from the checkpoint's rest pose: the controls
// that a learned policy's closed loop is compared with.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/config/shipped_files.h"
#include "diffusion_facilitator/core/dataset/discussion_timeline.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/baseline_policies.h"
#include "diffusion_facilitator/core/evaluation/distribution_distance.h"
#include "diffusion_facilitator/core/evaluation/head_contingency.h"
#include "diffusion_facilitator/core/evaluation/invitation_reach.h"
#include "diffusion_facilitator/core/policy/closed_loop_rollout.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/retarget/facilitator_retargeter.h"
#include "diffusion_facilitator/core/retarget/joint_travel.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"
#include "diffusion_facilitator/learning/policy/policy_factory.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

// The frame (or white, for a keypoints-only session) at half size with everyone's skeleton: the generated
// facilitator thick in red, the others thin in grey. Limbs that cross the seam are left out.
cv::Mat drawFrame(const cv::Mat& image, const PeopleFrame& people, int width, int height) {
  cv::Mat canvas;
  if (image.empty())
    canvas = cv::Mat(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  else
    cv::resize(image, canvas, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  const double sx = static_cast<double>(width) / people.image_width,
               sy = static_cast<double>(height) / people.image_height;
  for (const Person& p : people.people) {
    const bool generated = p.role == Role::kFacilitator;
    const cv::Scalar colour = generated ? cv::Scalar(0, 0, 230) : cv::Scalar(90, 90, 90);
    for (const auto& [a, b] : body25DrawnLimbs()) {
      const Keypoint& ka = p.keypoints[static_cast<std::size_t>(a)];
      const Keypoint& kb = p.keypoints[static_cast<std::size_t>(b)];
      if (!ka.valid() || !kb.valid() || std::abs(ka.x - kb.x) > people.image_width / 2.0) continue;
      cv::line(canvas, cv::Point2d(ka.x * sx, ka.y * sy), cv::Point2d(kb.x * sx, kb.y * sy), colour, generated ? 3 : 1,
               cv::LINE_AA);
    }
  }
  return canvas;
}

// One frame's retargeting input: `pose` at `joints` plus the per-step movements of `cumulative` (may be
// empty: the pose itself).
RetargetInput retargetInput(const Body25Pose& pose, const std::vector<int>& joints, const PolicyPrediction* cumulative,
                            int width, int height, double stamp) {
  RetargetInput in;
  in.stamp = stamp;
  in.image_width = width;
  in.image_height = height;
  in.joints = joints;
  for (int j : joints) in.current.push_back(pose[static_cast<std::size_t>(j)]);
  if (cumulative) {
    const PolicyPrediction steps = perStepDeltas(*cumulative);
    in.dx = steps.dx;
    in.dy = steps.dy;
  } else {
    in.dx.resize(0, static_cast<Eigen::Index>(joints.size()));
    in.dy.resize(0, static_cast<Eigen::Index>(joints.size()));
  }
  return in;
}

// The figures printed, kept for --metrics: one CSV row each.
class RolloutFigures {
 public:
  explicit RolloutFigures(std::string policy) : policy_(std::move(policy)) {}
  void add(const std::string& who, const std::string& metric, const std::string& state, const Interval& v) {
    rows_ << policy_ << ',' << who << ',' << metric << ',' << state << ',' << number(v.mean) << ',' << number(v.low)
          << ',' << number(v.high) << ',' << v.count << '\n';
  }
  void addValue(const std::string& who, const std::string& metric, double value, std::int64_t count) {
    rows_ << policy_ << ',' << who << ',' << metric << ",all," << number(value) << ",,," << count << '\n';
  }
  std::string csv() const { return "policy,who,metric,state,mean,low,high,count\n" + rows_.str(); }

 private:
  static std::string number(double v) {
    if (!std::isfinite(v)) return "nan";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", v);
    return buffer;
  }
  std::string policy_;
  std::ostringstream rows_;
};

// Beside Table II's mean, std and range: the median and the share of still frames, which tell a wrist that rests
// and then gestures (the human's) from one that never holds still.
void addStillness(const std::string& who, const DisplacementStats& wrist, RolloutFigures& figures) {
  figures.addValue(who, "wrist_median", wrist.median, wrist.pairs);
  figures.addValue(who, "wrist_still_share", wrist.still_share, wrist.pairs);
}

struct RobotMotion {
  JointTravel travel;
  DisplacementStats wrist;
};

void printMotion(const std::string& who, const RobotMotion& m, const std::string& figure_who, RolloutFigures& figures) {
  figures.addValue(figure_who, "wrist_mean", m.wrist.mean, m.wrist.pairs);
  figures.addValue(figure_who, "wrist_std", m.wrist.stddev, m.wrist.pairs);
  figures.addValue(figure_who, "wrist_range", m.wrist.range(), m.wrist.pairs);
  addStillness(figure_who, m.wrist, figures);
  std::printf("%-28s right wrist px/frame: mean %5.2f std %5.2f range %6.2f median %4.2f still %3.0f%% |", who.c_str(),
              m.wrist.mean, m.wrist.stddev, m.wrist.range(), m.wrist.median, 100.0 * m.wrist.still_share);
  for (std::size_t j = 0; j < m.travel.jointNames().size(); ++j)
    std::printf(" %s %.2f/%.2f", m.travel.jointNames()[j].c_str(), m.travel.travel(j), m.travel.range(j));
  std::printf("  (rad travelled / range, over %zu commands)\n", m.travel.commands());
}

// A sample of per-frame displacements with the 1 s block of each, optionally only the frames in one state.
struct WristSample {
  std::vector<double> values;
  std::vector<std::int64_t> blocks;
};
WristSample wristSample(const DisplacementAccumulator& acc, int fps, const std::vector<bool>& speaking = {},
                        bool state = true) {
  WristSample out;
  for (std::size_t i = 0; i < acc.displacements().size(); ++i) {
    const std::int64_t frame = acc.displacementFrames()[i];
    if (!speaking.empty() && speaking[static_cast<std::size_t>(frame)] != state) continue;
    out.values.push_back(acc.displacements()[i]);
    out.blocks.push_back(frame / std::max(1, fps));
  }
  return out;
}

// Wasserstein-1 distance of the right wrist's per-frame displacements to the human's, with a 95% interval
// from 1 s blocks, for the robot and for no motion (every displacement 0, as many as the robot's); then the
// same split by state (someone speaking, silence) where both sessions have a speaking timeline.
void printDistanceToReference(const Session& robot_session, const DisplacementAccumulator& robot,
                              const Session& human_session, const DisplacementAccumulator& human,
                              const std::string& metric, const char* of_whom, RolloutFigures& figures) {
  const int fps = static_cast<int>(std::lround(human_session.info().fps));
  // state: the figures' name of the split ("all", "speaking", "silence"); what: how the printed line says it.
  const auto print = [&](const char* state, const char* what, const WristSample& r, const WristSample& h) {
    if (r.values.empty() || h.values.empty()) return;
    const Interval moved = wasserstein1Interval(r.values, r.blocks, h.values, h.blocks);
    const Interval still =
        wasserstein1Interval(std::vector<double>(r.values.size(), 0.0), r.blocks, h.values, h.blocks);
    figures.add("robot", metric, state, moved);
    figures.add("no_motion", metric, state, still);
    std::printf(
        "right wrist px/frame, Wasserstein-1 to the human's %s (95%% interval, 1 s blocks)%s: robot %s, "
        "no motion %s\n",
        of_whom, what, formatInterval(moved, 3).c_str(), formatInterval(still, 3).c_str());
  };
  print("all", "", wristSample(robot, fps), wristSample(human, fps));
  const std::vector<bool> robot_speaking = speakingFrames(robot_session),
                          human_speaking = speakingFrames(human_session);
  if (robot_speaking.empty() || human_speaking.empty()) return;
  print("speaking", ", while someone speaks", wristSample(robot, fps, robot_speaking, true),
        wristSample(human, fps, human_speaking, true));
  print("silence", ", in silence", wristSample(robot, fps, robot_speaking, false),
        wristSample(human, fps, human_speaking, false));
}

// The head's direction over the first second of each participant's turn (head_contingency.h).
void printHeadContingency(const std::string& who, const std::string& figure_who,
                          const std::vector<TurnOnsetHead>& turns, RolloutFigures& figures) {
  if (turns.empty()) return;
  const HeadContingency h = summarizeHeadContingency(turns);
  std::printf(
      "%-28s head at turn onsets (first 1 s, %lld turns): angle to the new speaker %s deg, turned toward them "
      "in %s of turns (chance: about half), turned 5 deg or more toward them in %s (by %s deg; %s deg more than "
      "toward the others)\n",
      who.c_str(), static_cast<long long>(h.angle_deg.count), formatInterval(h.angle_deg, 1).c_str(),
      formatInterval(h.toward_share, 2).c_str(), formatInterval(h.turned_share, 2).c_str(),
      formatInterval(h.approach_deg, 1).c_str(), formatInterval(h.speaker_minus_decoy, 1).c_str());
  figures.add(figure_who, "head_angle_deg", "turn_onset", h.angle_deg);
  figures.add(figure_who, "head_toward_share", "turn_onset", h.toward_share);
  figures.add(figure_who, "head_turned_share", "turn_onset", h.turned_share);
  figures.add(figure_who, "head_approach_deg", "turn_onset", h.approach_deg);
  figures.add(figure_who, "head_speaker_minus_decoy_deg", "turn_onset", h.speaker_minus_decoy);
}

// The reach toward the invited candidates (invitation_reach.h); `still` scores a facilitator that never moves
// on the same windows.
void printInvitationReach(const std::string& who, const std::string& figure_who, const Session& session,
                          RolloutFigures& figures, bool still = false) {
  std::vector<WindowReach> at = reachAtInvitations(session), control = reachAtControlMoments(session);
  if (at.empty()) return;
  if (still)
    for (std::vector<WindowReach>* windows : {&at, &control})
      for (WindowReach& w : *windows) w = WindowReach{w.time_s};
  const InvitationReach r = summarizeInvitationReach(at, control);
  std::printf(
      "%-28s reach at invitations (first %.1f s, %lld invitations): toward a candidate in %s; at %lld other "
      "moments it reached in %s; lift %s\n",
      who.c_str(), InvitationReachOptions{}.window_s, static_cast<long long>(r.toward_share.count),
      formatInterval(r.toward_share, 2).c_str(), static_cast<long long>(r.control_share.count),
      formatInterval(r.control_share, 2).c_str(), formatInterval(r.lift, 2).c_str());
  figures.add(figure_who, "invite_toward_share", "invitation", r.toward_share);
  figures.add(figure_who, "reach_share", "control", r.control_share);
  figures.add(figure_who, "invite_reach_lift", "invitation", r.lift);
}

// The human facilitator of `session` through the same retargeter: what the robot would do if it copied them.
RobotMotion humanMotion(const Session& session, FacilitatorRetargeter retargeter) {
  RobotMotion m{JointTravel(retargeter.limits().jointNames()), facilitatorDisplacementStats(session, kRWrist, false)};
  const std::vector<int> joints = defaultFacilitatorJoints();
  for (std::int64_t i = 0; i < session.frameCount(); ++i) {
    const PeopleFrame& f = session.keypoints(i);
    const Person* human = f.facilitator();
    const RetargetOutput out = human ? retargeter.update(retargetInput(human->keypoints, joints, nullptr, f.image_width,
                                                                       f.image_height, session.stamp(i)))
                                     : retargeter.hold(session.stamp(i));
    m.travel.add(out.positions);
  }
  return m;
}

int rolloutPolicy(int argc, char** argv) {
  CommandLine cli(
      "rollout_policy",
      "The closed loop offline: the trained policy drives a generated facilitator in the facilitator's\n"
      "seat of SESSION, seeing the session's participants and its own pose. Writes a session folder with\n"
      "the participants and the generated facilitator (role facilitator); optionally a video.",
      {{"checkpoint", "trained checkpoint folder (plotted or keypoints conditioning, with a rest pose)", ""},
       {"session",
        "session folder whose participants the robot faces (simulated with facilitator: robot, "
        "or any recording: a human at the seat is replaced)",
        ""},
       {"output", "session folder to write", ""},
       {"video", "also write this video (.avi, MJPG) of the observation with the generated facilitator", ""},
       {"seat-azimuth-deg", "azimuth of the robot's seat (default: the session's facilitator seat, else 0)", ""},
       {"reference",
        "the same session with its human facilitator: their statistics and joint travel "
        "are printed beside the robot's",
        ""},
       {"urdf", "robot model for the joint travel", shippedFile("urdf/facilitator_robot.urdf")},
       {"retarget-config", "retargeting settings", shippedFile("config/retarget.yaml")},
       {"seed", "seed of the sampling noise", "0"},
       {"threads", "libtorch threads (1 is fastest at batch 1)", "1"},
       {"inference", "auto (the Eigen denoiser where the checkpoint allows it), eigen or libtorch", "auto"},
       {"sampler", "diffusion_x, ddpm or ddim instead of the checkpoint's sampler (an ablation)", ""},
       {"guidance-scale",
        "classifier-free guidance w instead of the checkpoint's (needs one trained with model.condition_dropout > 0; "
        "-1: keep)",
        "-1"},
       {"mean-scale",
        "the factor on the regressed mean of a checkpoint trained with model.mean_residual (0..1; -1: keep 1)", "-1"},
       {"invitation-decision",
        "a checkpoint trained with model.invitation_decision: drawn (from its head, each sample's, as trained), "
        "shared (one draw per decision, for all its samples), or invite / wait for every sample (a diagnostic)",
        "drawn"},
       {"metrics", "also write the printed figures to this CSV file (policy,who,metric,state,mean,low,high,count)", ""},
       {"baseline",
        "drive the robot with a simple policy instead of the checkpoint's: random_chunk, constant_velocity or "
        "nearest_chunk (the rest pose still comes from --checkpoint)",
        ""},
       {"dataset", "training dataset whose chunks --baseline plays (its observation spec must be the checkpoint's)",
        ""},
       {"label", "the policy's name in --metrics (default: --baseline, else the checkpoint folder's name)", ""},
       {"overwrite", "replace a session already in --output", "", true},
       {"config", "closed-loop settings, e.g. config/closed_loop.yaml (default: built-in)", ""},
       {"set", "override a setting, e.g. --set closed_loop.rest_pull_time_s=3 (repeatable)", ""}});
  if (!cli.parse(argc, argv)) return 0;
  const std::string checkpoint = cli.require("checkpoint");
  const std::string output = cli.require("output");
  const std::string video_path = cli.get("video");
  const std::string metrics_path = cli.get("metrics");
  const std::string baseline = cli.get("baseline");
  if (!baseline.empty() && cli.get("dataset").empty()) throw ConfigError("--baseline needs --dataset (its chunks)");
  // Outputs checked before any work: the session folder holds none of the inputs (nor lies in one), and an
  // existing video is replaced only with --overwrite. The video is written beside it and renamed at the end.
  const std::vector<std::string> inputs = {cli.get("session"), cli.get("reference"), checkpoint,
                                           cli.get("config"),  cli.get("urdf"),      cli.get("retarget-config"),
                                           cli.get("dataset")};
  checkOutputFolder(output, inputs, "--output");
  if (!metrics_path.empty()) checkOutputPath(metrics_path, inputs, true, "--metrics");
  // The video is made under a temporary name (keeping its extension, which selects the container) and
  // moved into place at the end; a failure on the way (an exception) removes the partial video.
  std::optional<AtomicOutputFile> video_output;
  if (!video_path.empty()) {
    checkOutputPath(video_path, inputs, cli.flag("overwrite"), "--video");
    const fs::path v(video_path);
    video_output.emplace(video_path,
                         (v.parent_path() / (v.stem().string() + ".tmp" + v.extension().string())).string());
  }
  const ConfigNode config = cli.config();
  config.rejectUnknownKeys({"closed_loop"});
  const Session session = Session::open(cli.require("session"));
  if (!session.keypointWarning().empty()) std::cerr << "rollout_policy: warning: " << session.keypointWarning() << "\n";
  const SessionInfo& info = session.info();

  ClosedLoopOptions options = ClosedLoopOptions::fromConfig(config.child("closed_loop"));
  options.facilitator_id = info.facilitator_id >= 0 ? info.facilitator_id : 0;
  for (const SeatInfo& seat : info.seats)
    if (seat.role == Role::kFacilitator) options.seat_azimuth = seat.azimuth;
  if (!cli.get("seat-azimuth-deg").empty()) options.seat_azimuth = cli.getDouble("seat-azimuth-deg") * M_PI / 180.0;

  PolicyLoadOptions load;
  load.seed = static_cast<std::uint64_t>(cli.getInt("seed"));
  load.threads = static_cast<int>(cli.getInt("threads"));
  load.inference = checkInferenceName(cli.get("inference"), "option --inference");
  load.sampler = cli.get("sampler");
  load.guidance_scale = cli.getDouble("guidance-scale");
  load.mean_scale = cli.getDouble("mean-scale");
  load.invitation_decision = cli.get("invitation-decision");
  std::unique_ptr<FacilitatorPolicy> policy;
  if (baseline.empty()) {
    policy = makeFacilitatorPolicy(checkpoint, load);
  } else {
    const DatasetReader dataset(cli.get("dataset"));
    auto made = makeBaselinePolicies({baseline}, dataset, load.seed);
    policy = std::move(made.front());
  }
  const RestPose rest = restPoseOf(checkpoint);
  ClosedLoopRollout rollout(*policy, rest, options);
  std::string label = cli.get("label");
  if (label.empty()) label = baseline.empty() ? fs::path(checkpoint).lexically_normal().filename().string() : baseline;
  if (label.rfind("policy_", 0) == 0) label = label.substr(7);
  RolloutFigures figures(label);
  std::cerr << "loaded " << describePolicy(*policy) << "\n";

  const RetargetConfig retarget_config = RetargetConfig::fromConfig(ConfigNode::loadFile(cli.get("retarget-config")));
  const FacilitatorRetargeter retargeter(retarget_config, RobotJointLimits::fromUrdfFile(cli.get("urdf")));
  FacilitatorRetargeter robot = retargeter;
  JointTravel robot_travel(retargeter.limits().jointNames());

  SessionWriterOptions wo;
  wo.ground_truth = false;  // the participants' clean poses are the input session's; the robot has none
  wo.overwrite = cli.flag("overwrite");
  SessionWriter writer(output, wo);
  cv::VideoWriter video;
  const int video_w = info.image_width / 2, video_h = info.image_height / 2;
  if (!video_path.empty()) {
    fs::create_directories(fs::absolute(video_path).parent_path());
    if (!video.open(video_output->temporaryPath(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), info.fps,
                    cv::Size(video_w, video_h)))
      throw FormatError(video_path + ": OpenCV cannot write this video (use an .avi name)");
  }

  // A policy observing the discussion context's oracle reads it from the session's own timeline (a robot-seat
  // session records the discussion the participants follow).
  const std::vector<DiscussionMoment> discussion = policy->spec().discussion_context == DiscussionContext::kOracle
                                                       ? discussionMoments(session)
                                                       : std::vector<DiscussionMoment>();
  int decisions = 0, dropped_frames = 0;
  double decision_ms = 0.0;
  for (std::int64_t i = 0; i < session.frameCount(); ++i) {
    const auto start = std::chrono::steady_clock::now();
    const ClosedLoopStep step =
        discussion.empty() ? rollout.step(session.keypoints(i))
                           : rollout.step(session.keypoints(i), discussion[static_cast<std::size_t>(i)]);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (step.decided) {
      ++decisions;
      decision_ms += ms;
    }
    if (step.dropped > 0) ++dropped_frames;
    robot_travel.add(robot
                         .update(retargetInput(step.facilitator.keypoints, step.remaining.joints, &step.remaining,
                                               info.image_width, info.image_height, session.stamp(i)))
                         .positions);
    writer.writeFrame(step.observation);
    if (video.isOpened())
      video.write(drawFrame(session.hasImages() ? session.image(i) : cv::Mat(), step.observation, video_w, video_h));
    if (i % 300 == 0 || i + 1 == session.frameCount())
      std::fprintf(stderr, "\r%lld/%lld frames", static_cast<long long>(i) + 1,
                   static_cast<long long>(session.frameCount()));
  }
  std::fprintf(stderr, "\n");

  SessionInfo out = info;
  out.name = fs::path(output).filename().string();
  out.source = "rollout";
  out.facilitator_id = options.facilitator_id;
  out.frames_kind = "none";
  out.video_file.clear();
  out.extra = info.extra ? YAML::Clone(info.extra) : YAML::Node(YAML::NodeType::Map);
  YAML::Node r(YAML::NodeType::Map);
  r["checkpoint"] = fs::absolute(checkpoint).lexically_normal().string();
  r["policy"] = describePolicy(*policy);
  r["input_session"] = fs::absolute(session.folder()).lexically_normal().string();
  r["seat_azimuth_deg"] = options.seat_azimuth * 180.0 / M_PI;
  r["execute_steps"] = rollout.executeSteps();
  r["decisions"] = decisions;
  r["frames_with_seat_detections_dropped"] = dropped_frames;
  r["closed_loop_config"] = YAML::Load(config.child("closed_loop").dump());
  out.extra["rollout"] = r;
  out.extra["facilitator"] = "generated";
  const std::string folder = writer.finish(out);
  if (video.isOpened()) {
    video.release();
    video_output->commit();
  }

  const Session written = Session::open(folder);
  std::printf(
      "%s: %lld frames, %d decisions (%.1f ms each, mean), detections at the robot's seat dropped in %d frames\n",
      folder.c_str(), static_cast<long long>(session.frameCount()), decisions,
      decisions > 0 ? decision_ms / decisions : 0.0, dropped_frames);
  const DisplacementAccumulator generated = facilitatorDisplacements(written, kRWrist, false);
  printMotion("robot (generated, closed loop)", RobotMotion{robot_travel, generated.stats()}, "robot", figures);
  const std::vector<TurnOnsetHead> robot_turns = headAtTurnOnsets(written, retarget_config.geometry);
  printHeadContingency("robot (generated, closed loop)", "robot", robot_turns, figures);
  const EquirectGeometry frame_geometry(info.image_width, info.image_height);
  const double rest_head_pan =
      headPanOf(rest.toPixels(frame_geometry, options.seat_azimuth), frame_geometry, retarget_config.geometry)
          .value_or(0.0);
  printHeadContingency("no motion (the rest pose)", "no_motion", stillHeadAtTurnOnsets(robot_turns, rest_head_pan),
                       figures);
  printInvitationReach("robot (generated, closed loop)", "robot", written, figures);
  printInvitationReach("no motion (the rest pose)", "no_motion", written, figures, true);
  if (!cli.get("reference").empty()) {
    const Session reference = Session::open(cli.get("reference"));
    printMotion("human facilitator (reference)", humanMotion(reference, retargeter), "human", figures);
    printHeadContingency("human facilitator (reference)", "human",
                         headAtTurnOnsets(reference, retarget_config.geometry), figures);
    printInvitationReach("human facilitator (reference)", "human", reference, figures);
    printDistanceToReference(written, generated, reference, facilitatorDisplacements(reference, kRWrist, false),
                             "wrist_w1", "(estimator keypoints)", figures);
    // A simulated reference also has the human's clean motion, which is what the robot's generated pose (a
    // command, with no estimator noise) should be compared with; the estimator adds about 1 px/frame of
    // jitter to the human's mean (docs/experiment.md).
    if (reference.hasGroundTruth()) {
      const DisplacementStats clean = facilitatorDisplacementStats(reference, kRWrist, true);
      figures.addValue("human_gt", "wrist_mean", clean.mean, clean.pairs);
      figures.addValue("human_gt", "wrist_std", clean.stddev, clean.pairs);
      figures.addValue("human_gt", "wrist_range", clean.range(), clean.pairs);
      addStillness("human_gt", clean, figures);
      std::printf("%-28s right wrist px/frame: mean %5.2f std %5.2f range %6.2f median %4.2f still %3.0f%%\n",
                  "human facilitator (truth)", clean.mean, clean.stddev, clean.range(), clean.median,
                  100.0 * clean.still_share);
      printDistanceToReference(written, generated, reference, facilitatorDisplacements(reference, kRWrist, true),
                               "wrist_w1_gt", "(ground truth)", figures);
    }
  }
  if (!metrics_path.empty()) {
    writeFileAtomically(metrics_path, figures.csv());
    std::printf("metrics: %s\n", metrics_path.c_str());
  }
  if (!video_path.empty()) std::printf("video: %s\n", video_path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("rollout_policy", rolloutPolicy, argc, argv); }
