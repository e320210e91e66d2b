// The simple baselines: constant velocity (least squares over the history, seam-aware, in the spec's
// pixels), retrieval of the nearest training chunk and the random-chunk control, and the training chunks
// read from a dataset's training split.
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/facilitator_track.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/baseline_policies.h"
#include "diffusion_facilitator/core/evaluation/displacement_metrics.h"
#include "diffusion_facilitator/core/evaluation/policy_evaluation.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/session.h"
#include "learning_test_session.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

ObservationSpec wristSpec() {
  ObservationSpec spec;
  spec.joints = {kRWrist};
  spec.history = 3;
  spec.history_stride = 2;
  spec.horizon = 4;
  spec.frame_width = 960;
  spec.frame_height = 480;
  return spec;
}

// A history (newest first) in which the facilitator's right wrist is at columns xs and rows ys.
PolicyObservation wristHistory(const std::vector<double>& xs, const std::vector<double>& ys, int width = 960) {
  PolicyObservation o;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    ObservedFrame f;
    f.people.image_width = width;
    f.people.image_height = width / 2;
    Person p;
    p.role = Role::kFacilitator;
    p.keypoints[kRWrist] = {xs[k], ys[k], 0.9};
    f.people.people.push_back(p);
    o.frames.push_back(f);
  }
  return o;
}

// Three frames of a seated facilitator (a whole upper body) centred at row cy, in the test session's frame.
PolicyObservation seatedAt(double cx, double cy) {
  PolicyObservation o;
  for (int k = 0; k < 3; ++k) {
    ObservedFrame f;
    f.people.image_width = test_session::kWidth;
    f.people.image_height = test_session::kHeight;
    f.people.people.push_back(test_session::makePerson(0, Role::kFacilitator, cx, cy + 0.5 * k));
    o.frames.push_back(f);
  }
  return o;
}

PolicyPrediction constantChunk(const ObservationSpec& spec, float step_x) {
  PolicyPrediction p = zeroPrediction(spec.joints, spec.horizon);
  for (int s = 0; s < spec.horizon; ++s) p.dx(s, 0) = step_x * static_cast<float>(s + 1);
  return p;
}

}  // namespace

TEST(ConstantVelocityPolicy, ExtrapolatesTheLeastSquaresVelocity) {
  ConstantVelocityPolicy cv(wristSpec());
  // x = 100, 96, 92 at t = 0, -2, -4: 2 px per frame; y steady apart from noise that averages out.
  PolicyPrediction p = cv.predict(wristHistory({100, 96, 92}, {50, 51, 50}));
  ASSERT_EQ(p.steps(), 4);
  EXPECT_NEAR(p.dx(0, 0), 2.0, 1e-5);
  EXPECT_NEAR(p.dx(3, 0), 8.0, 1e-5);
  EXPECT_NEAR(p.dy(3, 0), 0.0, 1e-5);
  // Across the seam: 958 -> 2 over 2 frames is +4 px, not -956.
  p = cv.predict(wristHistory({2, 958}, {50, 50}));
  EXPECT_NEAR(p.dx(0, 0), 2.0, 1e-5);
  // A 480-wide observation of a 960-wide spec: the velocity comes back in the spec's pixels.
  p = cv.predict(wristHistory({50, 48}, {20, 20}, 480));
  EXPECT_NEAR(p.dx(0, 0), 2.0, 1e-5);
  // One frame (or nobody) in view: no motion.
  EXPECT_TRUE(cv.predict(wristHistory({100}, {50})).dx.isZero());
  PolicyObservation nobody = wristHistory({100, 90}, {50, 50});
  for (ObservedFrame& f : nobody.frames) f.people.people.clear();
  EXPECT_TRUE(cv.predict(nobody).dx.isZero());
  nobody.frames[0].people.image_width = 0;
  EXPECT_THROW(cv.predict(nobody), InputError);
}

TEST(TrainingChunkPolicy, NearestRetrievesByFeaturesAndRandomIsSeeded) {
  const ObservationSpec spec = wristSpec();
  auto chunks = std::make_shared<TrainingChunks>();
  // Three training rows, their features made from three observations (the features are relative to the
  // facilitator's own direction, so the rows differ in elevation); chunk i moves i + 1 px per step.
  const std::vector<PolicyObservation> seen = {seatedAt(100, 60), seatedAt(300, 120), seatedAt(400, 180)};
  for (int i = 0; i < 3; ++i) {
    chunks->chunks.push_back(constantChunk(spec, static_cast<float>(i + 1)));
    std::vector<float> f;
    for (const ObservedFrame& frame : seen[static_cast<std::size_t>(i)].frames) {
      const std::vector<float> one = keypointFrameFeatures(frame.people, spec);
      f.insert(f.end(), one.begin(), one.end());
    }
    chunks->features.push_back(f);
  }
  TrainingChunkPolicy nearest(spec, chunks, TrainingChunkPolicy::Pick::kNearest);
  EXPECT_EQ(nearest.name(), "nearest_chunk");
  // A slightly moved copy of row 1's observation retrieves row 1; the K nearest start with it.
  const PolicyObservation query = seatedAt(10, 123);
  EXPECT_FLOAT_EQ(nearest.predict(query).dx(0, 0), 2.f);
  const std::vector<PolicyPrediction> three = nearest.predictSamples(query, 5);
  ASSERT_EQ(three.size(), 5u);
  EXPECT_FLOAT_EQ(three[0].dx(0, 0), 2.f);
  EXPECT_FLOAT_EQ(three[3].dx(0, 0), 2.f);  // only 3 rows: the nearest repeat

  TrainingChunkPolicy a(spec, chunks, TrainingChunkPolicy::Pick::kRandom, 7);
  TrainingChunkPolicy b(spec, chunks, TrainingChunkPolicy::Pick::kRandom, 7);
  std::set<float> drawn;
  for (int i = 0; i < 30; ++i) {
    const float x = a.predict(query).dx(0, 0);
    EXPECT_FLOAT_EQ(x, b.predict(query).dx(0, 0));  // same seed, same draws
    drawn.insert(x);
  }
  EXPECT_EQ(drawn.size(), 3u);  // it ignores the observation and covers the rows

  auto no_features = std::make_shared<TrainingChunks>();
  no_features->chunks = chunks->chunks;
  EXPECT_THROW(TrainingChunkPolicy(spec, no_features, TrainingChunkPolicy::Pick::kNearest), ConfigError);
  EXPECT_THROW(TrainingChunkPolicy(spec, std::make_shared<TrainingChunks>(), TrainingChunkPolicy::Pick::kRandom),
               ConfigError);
}

namespace {
// The small keypoints dataset of both tests below: a test session of `frames` frames in `dir`/session,
// 10-frame blocks, history 2 x 2, horizon 5, written to `dir`/keypoints.h5.
DatasetBuildOptions smallKeypointsDataset(const fs::path& dir, long long frames) {
  fs::remove_all(dir);
  test_session::Options so;
  so.frames = frames;
  so.images = false;
  const Session session = Session::open(test_session::writeSession((dir / "session").string(), so));
  DatasetBuildOptions o;
  o.spec.history = 2;
  o.spec.history_stride = 2;
  o.spec.horizon = 5;
  o.spec.execute_steps = 3;
  o.block_frames = 10;
  buildDataset(session, (dir / "keypoints.h5").string(), o);
  return o;
}
}  // namespace

TEST(TrainingChunks, ComeFromTheTrainingSplitAndRetrieveThemselves) {
  const fs::path dir = fs::temp_directory_path() / "df_baselines_test";
  smallKeypointsDataset(dir, 60);
  const DatasetReader reader((dir / "keypoints.h5").string());
  const TrainingChunks chunks = TrainingChunks::load(reader, true);
  const std::vector<std::int64_t> train = reader.samples(DatasetSplit::kTrain);
  ASSERT_EQ(chunks.chunks.size(), train.size());
  ASSERT_EQ(chunks.features.size(), train.size());
  EXPECT_EQ(static_cast<int>(chunks.features[0].size()), keypointFeatureDim(reader.spec()));
  // A training sample's chunk is its dataset target.
  std::vector<float> values;
  std::vector<std::uint8_t> valid;
  const std::size_t i = train.size() / 2;
  chunkTarget(reader.frames().track, train[i], reader.spec().horizon, reader.spec().frame_width, values, valid);
  const int joints = static_cast<int>(reader.spec().joints.size());
  for (int s = 0; s < reader.spec().horizon; ++s)
    for (int j = 0; j < joints; ++j)
      if (valid[static_cast<std::size_t>(s * joints + j)]) {
        EXPECT_FLOAT_EQ(chunks.chunks[i].dx(s, j), values[2 * static_cast<std::size_t>(s * joints + j)]);
      }
  // The baselines by name; retrieval with a training sample's own history returns its own chunk.
  auto policies = makeBaselinePolicies(baselinePolicyNames(), reader, 3);
  ASSERT_EQ(policies.size(), 3u);
  EXPECT_EQ(policies[1]->name(), "nearest_chunk");
  PolicyObservation own;
  for (const std::int64_t f : reader.historyOf(train[i])) own.frames.push_back({cv::Mat(), reader.frames().people(f)});
  EXPECT_TRUE(policies[1]->predict(own).dx.isApprox(chunks.chunks[i].dx));
  EXPECT_THROW(makeBaselinePolicies({"oracle"}, reader, 0), ConfigError);
  fs::remove_all(dir);
}

// The shuffled-observation control: a policy that uses what it sees (retrieval of its own training rows)
// gets worse when each row is shown another row's observation; one that ignores it (no motion) does not.
TEST(ShuffledObservations, HurtAPolicyThatUsesWhatItSeesAndNoOther) {
  const fs::path dir = fs::temp_directory_path() / "df_shuffled_test";
  DatasetBuildOptions o = smallKeypointsDataset(dir, 80);
  const Session session = Session::open((dir / "session").string());
  const DatasetReader reader((dir / "keypoints.h5").string());
  auto made = makeBaselinePolicies({"nearest_chunk"}, reader, 0);
  NoMotionPolicy still(reader.spec());
  EvaluationOptions eo;
  eo.split = DatasetSplit::kTrain;  // rows the retrieval holds: with its own observation it finds itself
  eo.samples = 2;
  eo.horizons_s = {};
  const EvaluationResult own = evaluatePolicies({made[0].get(), &still}, reader, session, eo);
  eo.shuffled_observations = true;
  const EvaluationResult shuffled = evaluatePolicies({made[0].get(), &still}, reader, session, eo);
  ASSERT_EQ(shuffled.policies.size(), 2u);
  EXPECT_EQ(shuffled.policies[0].name, "shuffled:nearest_chunk");
  EXPECT_EQ(shuffled.frames, own.frames);  // the same rows, scored against their own futures
  auto mean = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  };
  const int m = own.metricIndex("next_frame");
  EXPECT_LT(2.0 * mean(own.policies[0].metrics[m]), mean(shuffled.policies[0].metrics[m]))
      << "own " << mean(own.policies[0].metrics[m]) << ", shuffled " << mean(shuffled.policies[0].metrics[m]);
  EXPECT_EQ(own.policies[1].metrics[m], shuffled.policies[1].metrics[m]);

  // Rows of one time block have no other moment to borrow from.
  o.block_frames = 1000;
  o.eval_fraction = 1.0;
  buildDataset(session, (dir / "one_block.h5").string(), o);
  const DatasetReader one_block((dir / "one_block.h5").string());
  eo.split = DatasetSplit::kAll;
  EXPECT_THROW(evaluatePolicies({&still}, one_block, session, eo), InputError);
  fs::remove_all(dir);
}

namespace {
// Records the facilitator and the first participant of each observation's current frame; predicts no motion.
class RecordingPolicy : public NoMotionPolicy {
 public:
  using NoMotionPolicy::NoMotionPolicy;
  PolicyPrediction predict(const PolicyObservation& observation) override {
    const PeopleFrame& now = observation.current().people;
    seen_facilitator.push_back(now.facilitator() ? now.facilitator()->keypoints[kNeck].x : -1.0);
    for (const Person& p : now.people)
      if (p.role != Role::kFacilitator) {
        seen_participant.push_back(p.keypoints[kNeck].x);
        break;
      }
    return NoMotionPolicy::predict(observation);
  }
  std::string name() const override { return "recording"; }
  std::vector<double> seen_facilitator, seen_participant;
};
}  // namespace

// The facilitator lag in evaluation: each row shows the participants now and the facilitator lag frames
// earlier, and the target is the human's future from that lagged pose.
TEST(EvaluationFacilitatorLag, ShowsTheFacilitatorLateAndScoresTheCatchUp) {
  const fs::path dir = fs::temp_directory_path() / "df_eval_lag_test";
  smallKeypointsDataset(dir, 80);
  const Session session = Session::open((dir / "session").string());
  const DatasetReader reader((dir / "keypoints.h5").string());
  const ObservationSpec& spec = reader.spec();
  EvaluationOptions eo;
  eo.split = DatasetSplit::kAll;
  eo.samples = 1;
  eo.horizons_s = {};
  const int lag = 4;
  RecordingPolicy plain(spec);
  const EvaluationResult unlagged = evaluatePolicies({&plain}, reader, session, eo);
  eo.facilitator_lag_frames = lag;
  RecordingPolicy lagged(spec);
  const EvaluationResult r = evaluatePolicies({&lagged}, reader, session, eo);
  ASSERT_EQ(r.frames, unlagged.frames);
  const std::vector<std::int64_t> start = segmentStarts(reader.frames());
  const int m = r.metricIndex("next_frame");
  const Eigen::Index joints = static_cast<Eigen::Index>(spec.joints.size());
  int checked = 0;
  double lagged_error = 0.0, unlagged_error = 0.0;
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    const std::int64_t t = r.frames[i];
    const std::int64_t l = std::min<std::int64_t>(lag, t - start[static_cast<std::size_t>(t)]);
    // predict() then predictSamples(1) are each called once per row: entry 2 i is this row's predict().
    const PeopleFrame then = session.keypoints(t - l), now = session.keypoints(t);
    ASSERT_NE(then.facilitator(), nullptr);
    EXPECT_DOUBLE_EQ(lagged.seen_facilitator[2 * i], then.facilitator()->keypoints[kNeck].x) << "frame " << t;
    EXPECT_DOUBLE_EQ(lagged.seen_participant[2 * i], plain.seen_participant[2 * i]) << "frame " << t;
    // No motion's next-frame error is the one step from the lagged pose to t + 1: step l of t - l's chunk.
    std::vector<float> values;
    std::vector<std::uint8_t> valid;
    reader.frames().chunk(t - l, spec.horizon + static_cast<int>(l), values, valid);
    Chunk truth{Eigen::MatrixXf(1, joints), Eigen::MatrixXf(1, joints)};
    ChunkMask mask(1, joints);
    for (Eigen::Index j = 0; j < joints; ++j) {
      const std::size_t e = static_cast<std::size_t>(l * joints + j);
      truth.dx(0, j) = values[2 * e];
      truth.dy(0, j) = values[2 * e + 1];
      mask(0, j) = valid[e];
    }
    const Chunk zero{Eigen::MatrixXf::Zero(1, joints), Eigen::MatrixXf::Zero(1, joints)};
    EXPECT_NEAR(r.policies[0].metrics[m][i], nextFrameError(zero, truth, mask), 1e-9) << "frame " << t;
    lagged_error += r.policies[0].metrics[m][i];
    unlagged_error += unlagged.policies[0].metrics[m][i];
    if (l == lag) ++checked;
  }
  EXPECT_GT(checked, 0);
  // The test session's facilitator moves, so standing still is farther from the catch-up than from the next frame.
  EXPECT_GT(lagged_error, unlagged_error);

  eo.shuffled_observations = true;
  EXPECT_THROW(evaluatePolicies({&lagged}, reader, session, eo), ConfigError);
  eo.shuffled_observations = false;
  eo.facilitator_lag_frames = -1;
  EXPECT_THROW(evaluatePolicies({&lagged}, reader, session, eo), ConfigError);
  fs::remove_all(dir);
}
