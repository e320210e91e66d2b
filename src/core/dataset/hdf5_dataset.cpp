#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>

#include <hdf5.h>
#include <yaml-cpp/yaml.h>

#include "core/dataset/hdf5_file.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/dataset/discussion_timeline.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"

namespace diffusion_facilitator {
namespace {

namespace fs = std::filesystem;
using namespace hdf5;  // this file is the dataset schema on top of the HDF5 helpers

constexpr const char* kObservations = "observations";

// The dataset's per-frame columns, listed once: name, stored type, type in memory, the values, the shape
// (frames first). finish() writes and the reader reads by walking this list. `Frames` is DatasetFrames,
// const for the writer; `xy` is the facilitator's track interleaved (x, y) per joint, as stored.
template <typename Frames, typename XY, typename Visit>
void forEachFrameColumn(Frames& fr, XY& xy, hsize_t F, hsize_t P, hsize_t J, Visit&& visit) {
  visit("keypoints", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, fr.keypoints, std::vector<hsize_t>{F, P, 25, 3});
  visit("person_id", H5T_STD_I32LE, H5T_NATIVE_INT32, fr.person_id, std::vector<hsize_t>{F, P});
  visit("person_role", H5T_STD_U8LE, H5T_NATIVE_UINT8, fr.person_role, std::vector<hsize_t>{F, P});
  visit("facilitator_xy", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, xy, std::vector<hsize_t>{F, J, 2});
  visit("facilitator_valid", H5T_STD_U8LE, H5T_NATIVE_UINT8, fr.track.valid, std::vector<hsize_t>{F, J});
  visit("split", H5T_STD_U8LE, H5T_NATIVE_UINT8, fr.split, std::vector<hsize_t>{F});
  visit("block", H5T_STD_I32LE, H5T_NATIVE_INT32, fr.block, std::vector<hsize_t>{F});
  visit("session", H5T_STD_I32LE, H5T_NATIVE_INT32, fr.session, std::vector<hsize_t>{F});
}

// The session folders as one attribute, a YAML list (h5py reads it as a string; yaml.safe_load lists it).
std::string folderList(const std::vector<std::string>& folders) {
  YAML::Emitter out;
  out << YAML::Flow << folders;
  return out.c_str();
}

}  // namespace

PeopleFrame DatasetFrames::people(std::int64_t f) const {
  PeopleFrame frame;
  frame.frame_index = f;
  frame.image_width = image_width;
  frame.image_height = image_height;
  for (int p = 0; p < slots; ++p) {
    const std::size_t slot =
        static_cast<std::size_t>(f) * static_cast<std::size_t>(slots) + static_cast<std::size_t>(p);
    if (person_id[slot] < 0 && person_role[slot] == 0) {
      // An empty slot has id -1 and no keypoint; an untracked person (id -1) still has keypoints.
      bool any = false;
      for (int k = 0; k < 25 && !any; ++k) any = keypoints[(slot * 25 + static_cast<std::size_t>(k)) * 3 + 2] > 0.f;
      if (!any) continue;
    }
    Person person;
    person.id = person_id[slot];
    person.role = static_cast<Role>(person_role[slot]);
    for (int k = 0; k < 25; ++k) {
      const float* v = &keypoints[(slot * 25 + static_cast<std::size_t>(k)) * 3];
      person.keypoints[static_cast<std::size_t>(k)] = {v[0], v[1], v[2]};
    }
    frame.people.push_back(person);
  }
  return frame;
}

int DatasetFrames::chunk(std::int64_t t, int horizon, std::vector<float>& values,
                         std::vector<std::uint8_t>& mask) const {
  std::int64_t end = t + 1;
  if (t >= 0 && t < count)
    while (end < count && end <= t + horizon &&
           session[static_cast<std::size_t>(end)] == session[static_cast<std::size_t>(t)])
      ++end;
  return chunkTarget(track, t, horizon, image_width, values, mask, end);
}

std::vector<std::int64_t> segmentStarts(const DatasetFrames& frames) {
  const std::vector<std::uint8_t>& split = frames.split;
  const std::vector<std::int32_t>& session = frames.session;
  std::vector<std::int64_t> start(split.size(), 0);
  for (std::size_t f = 1; f < split.size(); ++f) {
    const bool same = split[f] == split[f - 1] && session[f] == session[f - 1];
    start[f] = same ? start[f - 1] : static_cast<std::int64_t>(f);
  }
  return start;
}

std::vector<std::int64_t> historyFrames(std::int64_t t, std::int64_t segment_start, const ObservationSpec& spec) {
  std::vector<std::int64_t> h;
  for (int k = 0; k < spec.history; ++k)
    h.push_back(std::max(segment_start, t - static_cast<std::int64_t>(k) * spec.history_stride));
  return h;
}

std::vector<std::int64_t> sampleFrames(const DatasetFrames& frames, const ObservationSpec& spec, int split) {
  std::vector<std::int64_t> out;
  std::vector<float> values;
  std::vector<std::uint8_t> mask;
  const std::int64_t H = spec.horizon;
  for (std::int64_t t = 0; t + 1 < frames.count; ++t) {
    const auto at = static_cast<std::size_t>(t);
    if (split >= 0 && frames.split[at] != split) continue;
    // The chunk must stay in t's split segment: a training target never reaches into held-out frames. The
    // last frames of a session (fewer than H ahead) are samples with the missing steps masked, as the end of
    // a recording is: chunk() never reaches into the next session.
    bool same = true;
    for (std::int64_t u = t + 1; u <= std::min(t + H, frames.count - 1) &&
                                 frames.session[static_cast<std::size_t>(u)] == frames.session[at] && same;
         ++u)
      same = frames.split[static_cast<std::size_t>(u)] == frames.split[at];
    if (!same) continue;
    if (frames.chunk(t, spec.horizon, values, mask) == 0) continue;
    out.push_back(t);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------- writer

struct DatasetWriter::Impl {
  std::string path;
  // Declared before the file handle, so that the file is closed before an unfinished temporary is removed.
  std::optional<AtomicOutputFile> output;
  DatasetMetadata meta;
  Handle file;
  Column observations;
  bool with_images = false;
  hsize_t images = 0;
  bool finished = false;
};

DatasetWriter::DatasetWriter(const std::string& path, const DatasetMetadata& metadata, int compression_level)
    : impl_(std::make_unique<Impl>()) {
  quietHdf5();
  metadata.spec.validate();
  Impl& m = *impl_;
  m.path = path;
  m.output.emplace(path);
  m.meta = metadata;
  m.with_images = isImageConditioning(metadata.spec.conditioning);
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  // The 1.10 file format: object headers and the superblock carry checksums (attributes included).
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST),
        m.output->temporaryPath() + ": cannot select the file format");
  errno = 0;
  m.file = Handle(H5Fcreate(m.output->temporaryPath().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!m.file.ok())
    throw FormatError(m.output->temporaryPath() + ": cannot create the dataset file" + writeFailureHint(errno));
  if (m.with_images) {
    const hsize_t s = static_cast<hsize_t>(metadata.spec.image_size);
    m.observations =
        createColumn(m.file.get(), kObservations, H5T_STD_U8LE, H5T_NATIVE_UINT8, {s, s, 3}, 1, compression_level);
  }
}

DatasetWriter::~DatasetWriter() {
  if (!impl_ || impl_->finished) return;
  impl_->observations.dataset.reset();
  impl_->file.reset();
  impl_->output->discard();
}

std::int64_t DatasetWriter::images() const { return static_cast<std::int64_t>(impl_->images); }

void DatasetWriter::appendImage(const cv::Mat& observation) {
  Impl& m = *impl_;
  if (m.finished) throw InputError("dataset writer already finished");
  if (!m.with_images) throw InputError("a " + conditioningName(m.meta.spec.conditioning) + " dataset stores no images");
  const int s = m.meta.spec.image_size;
  if (observation.rows != s || observation.cols != s || observation.type() != CV_8UC3)
    throw InputError("observation must be " + std::to_string(s) + "x" + std::to_string(s) + " 8-bit BGR, got " +
                     std::to_string(observation.cols) + "x" + std::to_string(observation.rows) + " of type " +
                     std::to_string(observation.type()));
  cv::Mat contiguous = observation.isContinuous() ? observation : observation.clone();
  appendRows(m.observations, m.images, 1, contiguous.data, kObservations);
  ++m.images;
}

void DatasetWriter::finish(const DatasetFrames& fr, const ActionNormalization& normalization, std::int64_t train_count,
                           std::int64_t eval_count) {
  Impl& m = *impl_;
  if (m.finished) return;
  const ObservationSpec& spec = m.meta.spec;
  const hsize_t F = static_cast<hsize_t>(fr.count), P = static_cast<hsize_t>(fr.slots);
  const hsize_t J = spec.joints.size(), H = static_cast<hsize_t>(spec.horizon);
  if (fr.count == 0) throw InputError(m.path + ": no frame to write; the dataset would be empty");
  if (m.with_images && m.images != F)
    throw InputError(m.path + ": " + std::to_string(m.images) + " observation images for " + std::to_string(F) +
                     " frames");
  if (fr.track.frames != fr.count || fr.track.joints != static_cast<int>(J))
    throw InputError(m.path + ": the facilitator track does not match the frames or the joint set");
  if (normalization.dims() != 2 * J * H) throw InputError("normalisation statistics have the wrong size");
  const hid_t f = m.file.get();
  std::vector<float> xy(static_cast<std::size_t>(F * J * 2));
  for (std::size_t i = 0; i < static_cast<std::size_t>(F * J); ++i) {
    xy[2 * i] = fr.track.x[i];
    xy[2 * i + 1] = fr.track.y[i];
  }
  forEachFrameColumn(fr, xy, F, P, J,
                     [&](const char* name, hid_t file_type, hid_t mem_type, const auto& values,
                         const std::vector<hsize_t>& dims) { writeArray(f, name, file_type, mem_type, values, dims); });
  Handle group = must(H5Gcreate2(f, "normalization", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                      "cannot create the normalization group");
  writeArray(group.get(), "action_mean", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, normalization.mean, {H, J, 2});
  writeArray(group.get(), "action_std", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, normalization.std, {H, J, 2});
  writeNumericAttribute<std::int64_t>(group.get(), "count", H5T_NATIVE_INT64, normalization.count, false);
  group.reset();

  const DatasetMetadata& d = m.meta;
  YAML::Emitter spec_yaml;
  spec_yaml << spec.toYaml();
  writeNumericAttribute<std::int64_t>(f, "format_version", H5T_NATIVE_INT64, {kDatasetFormatVersion}, true);
  writeStringAttribute(f, "software_version", d.software_version);
  writeStringAttribute(f, "observation_spec", spec_yaml.c_str());
  writeStringAttribute(f, "action_source", d.action_source);
  writeStringAttribute(f, "channel_order", "BGR");
  writeStringAttribute(f, "session_name", d.session_name);
  writeStringAttribute(f, "session_folders", folderList(d.session_folders));
  writeNumericAttribute<std::uint64_t>(f, "seed", H5T_NATIVE_UINT64, {d.seed}, true);
  writeStringAttribute(f, "build_config", d.build_config);
  writeNumericAttribute<std::int64_t>(f, "block_frames", H5T_NATIVE_INT64, {d.block_frames}, true);
  writeNumericAttribute<double>(f, "eval_fraction", H5T_NATIVE_DOUBLE, {d.eval_fraction}, true);
  writeNumericAttribute<std::int64_t>(f, "frames", H5T_NATIVE_INT64, {fr.count}, true);
  writeNumericAttribute<std::int64_t>(f, "train_count", H5T_NATIVE_INT64, {train_count}, true);
  writeNumericAttribute<std::int64_t>(f, "eval_count", H5T_NATIVE_INT64, {eval_count}, true);
  writeNumericAttribute<std::int64_t>(f, "failures", H5T_NATIVE_INT64, {fr.track.failures}, true);
  m.observations.dataset.reset();
  errno = 0;
  checkWrite(H5Fflush(f, H5F_SCOPE_GLOBAL), m.output->temporaryPath() + ": flush failed");
  m.file.reset();
  m.output->commit();
  m.finished = true;
}

// ---------------------------------------------------------------------------------------------- reader

struct DatasetReader::Impl {
  std::string path;
  DatasetMetadata meta;
  ActionNormalization norm;
  DatasetFrames frames;
  Handle file;
  Handle observations;
  std::vector<std::int64_t> segment_start;
  std::vector<float> features;  // keypoints conditioning: frames x keypointFrameFeatureDim
  std::vector<float> context;   // discussion_context oracle: frames x discussionContextDim

  Handle openDataset(const std::string& name, const std::vector<hsize_t>& expected, hid_t dapl = H5P_DEFAULT) const {
    if (H5Lexists(file.get(), name.c_str(), H5P_DEFAULT) <= 0)
      throw FormatError(path + ": dataset '" + name + "' is missing; not a diffusion_facilitator dataset?");
    Handle d = must(H5Dopen2(file.get(), name.c_str(), dapl), H5Dclose, path + ": cannot open dataset " + name);
    Handle space(H5Dget_space(d.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    if (dims != expected) throw FormatError(path + ": dataset " + name + " has an unexpected shape");
    return d;
  }

  template <typename T>
  std::vector<T> readAll(const std::string& name, hid_t mem_type, const std::vector<hsize_t>& dims) const {
    Handle d = openDataset(name, dims);
    std::size_t n = 1;
    for (hsize_t s : dims) n *= s;
    std::vector<T> v(n);
    if (n > 0)
      check(H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
            path + ": cannot read " + name + " (a checksum failed or the file is truncated: corrupt file)");
    return v;
  }
};

DatasetReader::DatasetReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  quietHdf5();
  Impl& m = *impl_;
  m.path = path;
  if (!fs::is_regular_file(path)) throw FormatError(path + ": dataset file does not exist");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw FormatError(path + ": not an HDF5 file (or truncated)");
  m.file = must(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                path + ": cannot open (truncated or corrupt?)");
  const hid_t f = m.file.get();
  DatasetMetadata& d = m.meta;
  try {
    d.format_version = readNumericAttribute<std::int64_t>(f, path, "format_version", H5T_NATIVE_INT64).at(0);
    if (d.format_version != kDatasetFormatVersion)
      throw FormatError(path + ": dataset format version " + std::to_string(d.format_version) +
                        ", but this software reads "
                        "version " +
                        std::to_string(kDatasetFormatVersion) + "; rebuild it with build_dataset");
    d.software_version = readStringAttribute(f, path, "software_version");
    YAML::Node spec_node;
    try {
      spec_node = YAML::Load(readStringAttribute(f, path, "observation_spec"));
    } catch (const YAML::Exception& e) {
      throw FormatError(path + ": the observation_spec attribute is not valid YAML (" + e.what() + ")");
    }
    d.spec = ObservationSpec::fromYaml(spec_node, path);
    d.action_source = readStringAttribute(f, path, "action_source");
    d.session_name = readStringAttribute(f, path, "session_name");
    try {
      d.session_folders = YAML::Load(readStringAttribute(f, path, "session_folders")).as<std::vector<std::string>>();
    } catch (const YAML::Exception& e) {
      throw FormatError(path + ": the session_folders attribute is not a YAML list (" + e.what() + ")");
    }
    d.seed = readNumericAttribute<std::uint64_t>(f, path, "seed", H5T_NATIVE_UINT64).at(0);
    d.build_config = readStringAttribute(f, path, "build_config");
    d.block_frames = readNumericAttribute<std::int64_t>(f, path, "block_frames", H5T_NATIVE_INT64).at(0);
    d.eval_fraction = readNumericAttribute<double>(f, path, "eval_fraction", H5T_NATIVE_DOUBLE).at(0);
    d.frames = readNumericAttribute<std::int64_t>(f, path, "frames", H5T_NATIVE_INT64).at(0);
    d.train_count = readNumericAttribute<std::int64_t>(f, path, "train_count", H5T_NATIVE_INT64).at(0);
    d.eval_count = readNumericAttribute<std::int64_t>(f, path, "eval_count", H5T_NATIVE_INT64).at(0);
    d.failures = readNumericAttribute<std::int64_t>(f, path, "failures", H5T_NATIVE_INT64).at(0);
  } catch (const ConfigError& e) {
    throw FormatError(path + ": " + e.what());
  } catch (const std::out_of_range&) {
    throw FormatError(path + ": an attribute is empty");
  }
  const ObservationSpec& spec = d.spec;
  if (d.frames <= 0) throw FormatError(path + ": the dataset has no frame");
  DatasetFrames& fr = m.frames;
  fr.count = d.frames;
  fr.image_width = spec.frame_width;
  fr.image_height = spec.frame_height;
  const hsize_t F = static_cast<hsize_t>(d.frames), J = spec.joints.size(), H = static_cast<hsize_t>(spec.horizon);
  // The slot count is whatever the builder found; read it from the column's shape.
  {
    if (H5Lexists(f, "person_id", H5P_DEFAULT) <= 0) throw FormatError(path + ": dataset 'person_id' is missing");
    Handle ds = must(H5Dopen2(f, "person_id", H5P_DEFAULT), H5Dclose, path + ": cannot open person_id");
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    hsize_t dims[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space.get()) != 2) throw FormatError(path + ": person_id has an unexpected shape");
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    fr.slots = static_cast<int>(dims[1]);
  }
  const hsize_t P = static_cast<hsize_t>(fr.slots);
  std::vector<float> xy;
  forEachFrameColumn(fr, xy, F, P, J,
                     [&](const char* name, hid_t, hid_t mem_type, auto& values, const std::vector<hsize_t>& dims) {
                       values = m.readAll<typename std::decay_t<decltype(values)>::value_type>(name, mem_type, dims);
                     });
  fr.track.joints = static_cast<int>(J);
  fr.track.frames = d.frames;
  fr.track.failures = d.failures;
  fr.track.x.resize(static_cast<std::size_t>(F * J));
  fr.track.y.resize(static_cast<std::size_t>(F * J));
  for (std::size_t i = 0; i < static_cast<std::size_t>(F * J); ++i) {
    fr.track.x[i] = xy[2 * i];
    fr.track.y[i] = xy[2 * i + 1];
  }
  for (float v : fr.keypoints)
    if (!std::isfinite(v)) throw FormatError(path + ": a stored keypoint is not finite (corrupt file?)");
  m.norm.mean = m.readAll<float>("normalization/action_mean", H5T_NATIVE_FLOAT, {H, J, 2});
  m.norm.std = m.readAll<float>("normalization/action_std", H5T_NATIVE_FLOAT, {H, J, 2});
  {
    Handle group = must(H5Gopen2(f, "normalization", H5P_DEFAULT), H5Gclose, path + ": cannot open normalization");
    m.norm.count = H5Aexists(group.get(), "count") > 0
                       ? readNumericAttribute<std::int64_t>(group.get(), path, "count", H5T_NATIVE_INT64)
                       : std::vector<std::int64_t>();
    if (m.norm.count.size() != m.norm.mean.size()) m.norm.count.assign(m.norm.mean.size(), 0);
  }
  for (float sd : m.norm.std)
    if (!(sd > 0.f) || !std::isfinite(sd)) throw FormatError(path + ": normalisation std must be positive and finite");
  for (float mu : m.norm.mean)
    if (!std::isfinite(mu)) throw FormatError(path + ": normalisation mean is not finite");
  if (isImageConditioning(spec.conditioning)) {
    const hsize_t s = static_cast<hsize_t>(spec.image_size);
    // A bounded chunk cache (a few images) keeps the reader's memory flat whatever the file size.
    Handle dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
    H5Pset_chunk_cache(dapl.get(), 521, 4u << 20, 1.0);
    m.observations = m.openDataset(kObservations, {F, s, s, 3}, dapl.get());
  } else {
    const int dim = keypointFrameFeatureDim(spec);
    m.features.reserve(static_cast<std::size_t>(F) * static_cast<std::size_t>(dim));
    for (std::int64_t t = 0; t < d.frames; ++t) {
      const std::vector<float> v = keypointFrameFeatures(fr.people(t), spec);
      m.features.insert(m.features.end(), v.begin(), v.end());
    }
  }
  if (d.session_folders.empty()) throw FormatError(path + ": the session_folders attribute lists no session");
  for (std::int32_t k : fr.session)
    if (k < 0 || static_cast<std::size_t>(k) >= d.session_folders.size())
      throw FormatError(path + ": a frame's session index " + std::to_string(k) + " is not one of the " +
                        std::to_string(d.session_folders.size()) + " session_folders (corrupt file?)");
  m.segment_start = segmentStarts(fr);
  if (spec.discussion_context == DiscussionContext::kOracle) {
    const std::vector<DiscussionMoment> discussion = datasetDiscussionMoments(fr, d.session_folders, path);
    for (std::int64_t t = 0; t < d.frames; ++t) {
      const std::vector<float> v =
          discussionContextFeatures(discussion[static_cast<std::size_t>(t)], fr.people(t), spec);
      m.context.insert(m.context.end(), v.begin(), v.end());
    }
  }
}

DatasetReader::~DatasetReader() = default;

const std::string& DatasetReader::path() const { return impl_->path; }
const DatasetMetadata& DatasetReader::metadata() const { return impl_->meta; }
const ActionNormalization& DatasetReader::normalization() const { return impl_->norm; }
const DatasetFrames& DatasetReader::frames() const { return impl_->frames; }

std::vector<std::int64_t> DatasetReader::samples(DatasetSplit split) const {
  return sampleFrames(impl_->frames, impl_->meta.spec,
                      split == DatasetSplit::kAll ? -1 : (split == DatasetSplit::kEval ? 1 : 0));
}

std::vector<std::int64_t> DatasetReader::historyOf(std::int64_t t) const {
  if (t < 0 || t >= impl_->frames.count)
    throw InputError("dataset frame " + std::to_string(t) + " outside 0.." + std::to_string(impl_->frames.count - 1));
  return historyFrames(t, impl_->segment_start[static_cast<std::size_t>(t)], impl_->meta.spec);
}

DatasetBatch DatasetReader::read(const std::vector<std::int64_t>& samples) const {
  const Impl& m = *impl_;
  const ObservationSpec& spec = m.meta.spec;
  DatasetBatch b;
  b.samples = samples;
  std::vector<float> values;
  std::vector<std::uint8_t> mask;
  const bool images = isImageConditioning(spec.conditioning);
  const hsize_t s = static_cast<hsize_t>(spec.image_size);
  const std::size_t image_bytes = static_cast<std::size_t>(s * s * 3);
  const std::size_t frame_dim = images ? 0 : static_cast<std::size_t>(keypointFrameFeatureDim(spec));
  Handle file_space, mem_space;
  const hsize_t count[4] = {1, s, s, 3};
  if (images) {
    file_space = Handle(H5Dget_space(m.observations.get()), H5Sclose);
    mem_space = Handle(H5Screate_simple(4, count, nullptr), H5Sclose);
    b.images.resize(samples.size() * static_cast<std::size_t>(spec.history) * image_bytes);
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const std::vector<std::int64_t> history = historyOf(samples[k]);
    for (std::size_t h = 0; h < history.size(); ++h) {
      const std::int64_t f = history[h];
      if (images) {
        const hsize_t start[4] = {static_cast<hsize_t>(f), 0, 0, 0};
        check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "bad selection");
        check(H5Dread(m.observations.get(), H5T_NATIVE_UINT8, mem_space.get(), file_space.get(), H5P_DEFAULT,
                      b.images.data() + (k * history.size() + h) * image_bytes),
              m.path + ": cannot read observation of frame " + std::to_string(f) + " (truncated or corrupt file?)");
      } else {
        const auto first = m.features.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(f) * frame_dim);
        b.features.insert(b.features.end(), first, first + static_cast<std::ptrdiff_t>(frame_dim));
      }
    }
    if (!m.context.empty()) {
      const auto dim = static_cast<std::size_t>(discussionContextDim(spec));
      const auto first = m.context.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(samples[k]) * dim);
      b.features.insert(b.features.end(), first, first + static_cast<std::ptrdiff_t>(dim));
    }
    m.frames.chunk(samples[k], spec.horizon, values, mask);
    b.actions.insert(b.actions.end(), values.begin(), values.end());
    b.action_valid.insert(b.action_valid.end(), mask.begin(), mask.end());
  }
  return b;
}

}  // namespace diffusion_facilitator
