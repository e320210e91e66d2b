#include "diffusion_facilitator/core/evaluation/baseline_policies.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "diffusion_facilitator/core/dataset/facilitator_track.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"

namespace diffusion_facilitator {
namespace {

bool usable(const Keypoint& k, double min_confidence) {
  return std::isfinite(k.x) && std::isfinite(k.y) && k.confidence >= min_confidence && k.valid();
}

std::vector<float> observationFeatures(const std::vector<const PeopleFrame*>& frames, const ObservationSpec& spec) {
  std::vector<float> out;
  out.reserve(static_cast<std::size_t>(keypointFeatureDim(spec)));
  for (const PeopleFrame* f : frames) {
    const std::vector<float> one = keypointFrameFeatures(*f, spec);
    out.insert(out.end(), one.begin(), one.end());
  }
  return out;
}

// A dataset target (cumulative displacements, invalid entries 0) as a chunk; an invalid step holds the
// joint's previous valid displacement, so an executed chunk does not jump back to the start.
PolicyPrediction chunkFromTarget(const std::vector<float>& values, const std::vector<std::uint8_t>& valid,
                                 const ObservationSpec& spec) {
  const int joints = static_cast<int>(spec.joints.size());
  PolicyPrediction p = zeroPrediction(spec.joints, spec.horizon);
  for (int j = 0; j < joints; ++j) {
    float x = 0.f, y = 0.f;
    for (int s = 0; s < spec.horizon; ++s) {
      const std::size_t e =
          static_cast<std::size_t>(s) * static_cast<std::size_t>(joints) + static_cast<std::size_t>(j);
      if (valid[e]) {
        x = values[2 * e];
        y = values[2 * e + 1];
      }
      p.dx(s, j) = x;
      p.dy(s, j) = y;
    }
  }
  return p;
}

}  // namespace

ConstantVelocityPolicy::ConstantVelocityPolicy(ObservationSpec spec) : spec_(std::move(spec)) {}

PolicyPrediction ConstantVelocityPolicy::predict(const PolicyObservation& observation) {
  const PeopleFrame& now = observation.current().people;
  if (now.image_width <= 0 || now.image_height <= 0)
    throw InputError("constant_velocity: the observation has no image size");
  PolicyPrediction p = zeroPrediction(spec_.joints, spec_.horizon);
  const Person* current = now.facilitator();
  if (!current) return p;
  const EquirectGeometry geometry(now.image_width, now.image_height);
  const double to_spec = static_cast<double>(spec_.frame_width) / static_cast<double>(now.image_width);
  for (std::size_t c = 0; c < spec_.joints.size(); ++c) {
    const auto j = static_cast<std::size_t>(spec_.joints[c]);
    const Keypoint& origin = current->keypoints[j];
    if (!usable(origin, spec_.min_confidence)) continue;
    // (time in frames, displacement from the current position) for each frame the joint is seen in.
    std::vector<double> t, x, y;
    for (std::size_t k = 0; k < observation.frames.size(); ++k) {
      const Person* f = observation.frames[k].people.facilitator();
      if (!f || !usable(f->keypoints[j], spec_.min_confidence)) continue;
      const Eigen::Vector2d d =
          geometry.seamAwareDifference({origin.x, origin.y}, {f->keypoints[j].x, f->keypoints[j].y});
      t.push_back(-static_cast<double>(k) * spec_.history_stride);
      x.push_back(d.x());
      y.push_back(d.y());
    }
    if (t.size() < 2) continue;
    const double n = static_cast<double>(t.size());
    const double mt = std::accumulate(t.begin(), t.end(), 0.0) / n;
    const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
    const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
    double stt = 0.0, stx = 0.0, sty = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      stt += (t[i] - mt) * (t[i] - mt);
      stx += (t[i] - mt) * (x[i] - mx);
      sty += (t[i] - mt) * (y[i] - my);
    }
    if (stt <= 0.0) continue;  // all seen at the same time: no velocity
    const double vx = stx / stt * to_spec, vy = sty / stt * to_spec;
    for (int s = 0; s < spec_.horizon; ++s) {
      p.dx(s, static_cast<Eigen::Index>(c)) = static_cast<float>(vx * (s + 1));
      p.dy(s, static_cast<Eigen::Index>(c)) = static_cast<float>(vy * (s + 1));
    }
  }
  return p;
}

TrainingChunks TrainingChunks::load(const DatasetReader& dataset, bool with_features) {
  const ObservationSpec& spec = dataset.spec();
  const std::vector<std::int64_t> samples = dataset.samples(DatasetSplit::kTrain);
  if (samples.empty()) throw InputError("dataset '" + dataset.path() + "' has no training sample to retrieve from");
  TrainingChunks out;
  std::vector<float> values;
  std::vector<std::uint8_t> valid;
  for (const std::int64_t t : samples) {
    dataset.frames().chunk(t, spec.horizon, values, valid);
    out.chunks.push_back(chunkFromTarget(values, valid, spec));
    if (!with_features) continue;
    std::vector<PeopleFrame> history;
    for (const std::int64_t f : dataset.historyOf(t)) history.push_back(dataset.frames().people(f));
    std::vector<const PeopleFrame*> frames;
    frames.reserve(history.size());
    for (const PeopleFrame& f : history) frames.push_back(&f);
    out.features.push_back(observationFeatures(frames, spec));
  }
  return out;
}

TrainingChunkPolicy::TrainingChunkPolicy(ObservationSpec spec, std::shared_ptr<const TrainingChunks> chunks, Pick pick,
                                         std::uint64_t seed)
    : spec_(std::move(spec)), chunks_(std::move(chunks)), pick_(pick), rng_(seed) {
  if (!chunks_ || chunks_->chunks.empty()) throw ConfigError(name() + ": no training chunk");
  if (pick_ == Pick::kNearest && chunks_->features.size() != chunks_->chunks.size())
    throw ConfigError("nearest_chunk needs the training chunks' features");
}

PolicyPrediction TrainingChunkPolicy::predict(const PolicyObservation& observation) {
  return predictSamples(observation, 1).front();
}

std::vector<PolicyPrediction> TrainingChunkPolicy::predictSamples(const PolicyObservation& observation, int count) {
  if (count < 1) throw InputError(name() + ": count must be >= 1");
  std::vector<PolicyPrediction> out;
  const std::size_t n = chunks_->chunks.size();
  if (pick_ == Pick::kRandom) {
    std::uniform_int_distribution<std::size_t> any(0, n - 1);
    for (int k = 0; k < count; ++k) out.push_back(chunks_->chunks[any(rng_)]);
    return out;
  }
  std::vector<const PeopleFrame*> frames;
  for (const ObservedFrame& f : observation.frames) frames.push_back(&f.people);
  if (frames.empty()) throw InputError("nearest_chunk: the observation has no frame");
  const std::vector<float> query = observationFeatures(frames, spec_);
  std::vector<std::pair<double, std::size_t>> distance(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<float>& row = chunks_->features[i];
    if (row.size() != query.size())
      throw InputError("nearest_chunk: the observation has " + std::to_string(query.size()) +
                       " features, the training rows " + std::to_string(row.size()));
    double d = 0.0;
    for (std::size_t e = 0; e < row.size(); ++e) d += (row[e] - query[e]) * (row[e] - query[e]);
    distance[i] = {d, i};
  }
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(count), n);
  std::partial_sort(distance.begin(), distance.begin() + static_cast<std::ptrdiff_t>(k), distance.end());
  // Fewer training rows than samples asked: the nearest repeat.
  for (int s = 0; s < count; ++s) out.push_back(chunks_->chunks[distance[static_cast<std::size_t>(s) % k].second]);
  return out;
}

const std::vector<std::string>& baselinePolicyNames() {
  static const std::vector<std::string> names = {"constant_velocity", "nearest_chunk", "random_chunk"};
  return names;
}

std::vector<std::unique_ptr<FacilitatorPolicy>> makeBaselinePolicies(const std::vector<std::string>& names,
                                                                     const DatasetReader& dataset, std::uint64_t seed) {
  for (const std::string& n : names)
    if (std::find(baselinePolicyNames().begin(), baselinePolicyNames().end(), n) == baselinePolicyNames().end())
      throw ConfigError("unknown baseline '" + n + "': known are constant_velocity, nearest_chunk, random_chunk");
  const bool nearest = std::find(names.begin(), names.end(), "nearest_chunk") != names.end();
  const bool random = std::find(names.begin(), names.end(), "random_chunk") != names.end();
  std::shared_ptr<const TrainingChunks> chunks;
  if (nearest || random) chunks = std::make_shared<const TrainingChunks>(TrainingChunks::load(dataset, nearest));
  std::vector<std::unique_ptr<FacilitatorPolicy>> out;
  for (const std::string& n : names) {
    if (n == "constant_velocity")
      out.push_back(std::make_unique<ConstantVelocityPolicy>(dataset.spec()));
    else if (n == "nearest_chunk")
      out.push_back(std::make_unique<TrainingChunkPolicy>(dataset.spec(), chunks, TrainingChunkPolicy::Pick::kNearest));
    else
      out.push_back(
          std::make_unique<TrainingChunkPolicy>(dataset.spec(), chunks, TrainingChunkPolicy::Pick::kRandom, seed));
  }
  return out;
}

}  // namespace diffusion_facilitator
