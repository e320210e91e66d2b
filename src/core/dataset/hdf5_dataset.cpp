#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include <hdf5.h>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

namespace fs = std::filesystem;

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = -1;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  herr_t (*closer_)(hid_t) = nullptr;
};

void quietHdf5() {
  // HDF5 prints an error stack to stderr by default; the core reports through exceptions instead.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw FormatError(what);
}

Handle must(hid_t id, herr_t (*closer)(hid_t), const std::string& what) {
  if (id < 0) throw FormatError(what);
  return Handle(id, closer);
}

Handle stringType() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

void writeStringAttribute(hid_t obj, const std::string& name, const std::string& value) {
  Handle type = stringType();
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr = must(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                     "cannot create attribute " + name);
  const char* data = value.c_str();
  check(H5Awrite(attr.get(), type.get(), &data), "cannot write attribute " + name);
}

template <typename T>
void writeNumericAttribute(hid_t obj, const std::string& name, hid_t type, const std::vector<T>& values, bool scalar) {
  const hsize_t n = values.size();
  Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle attr = must(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                     "cannot create attribute " + name);
  check(H5Awrite(attr.get(), type, values.data()), "cannot write attribute " + name);
}

Handle openAttribute(hid_t obj, const std::string& file, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) throw FormatError(file + ": attribute '" + name + "' is missing");
  return must(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, file + ": cannot open attribute " + name);
}

std::string readStringAttribute(hid_t obj, const std::string& file, const std::string& name) {
  Handle attr = openAttribute(obj, file, name);
  Handle type = stringType();
  char* data = nullptr;
  check(H5Aread(attr.get(), type.get(), &data), file + ": cannot read attribute " + name);
  std::string value = data ? data : "";
  H5free_memory(data);
  return value;
}

template <typename T>
std::vector<T> readNumericAttribute(hid_t obj, const std::string& file, const std::string& name, hid_t type) {
  Handle attr = openAttribute(obj, file, name);
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) throw FormatError(file + ": attribute " + name + " is unreadable");
  std::vector<T> values(static_cast<std::size_t>(n));
  check(H5Aread(attr.get(), type, values.data()), file + ": cannot read attribute " + name);
  return values;
}

// An extendible, chunked dataset appended to along its first axis.
struct Column {
  Handle dataset;
  hid_t mem_type = -1;
  std::vector<hsize_t> row_shape;  // dims after the first
  std::size_t rowElements() const {
    std::size_t n = 1;
    for (hsize_t d : row_shape) n *= d;
    return n;
  }
};

Column createColumn(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type,
                    const std::vector<hsize_t>& row_shape, hsize_t chunk_rows, int deflate) {
  std::vector<hsize_t> dims{0}, max_dims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (hsize_t d : row_shape) {
    dims.push_back(d);
    max_dims.push_back(d);
    chunk.push_back(d);
  }
  const int rank = static_cast<int>(dims.size());
  Handle space(H5Screate_simple(rank, dims.data(), max_dims.data()), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  check(H5Pset_chunk(dcpl.get(), rank, chunk.data()), "cannot set chunking of " + name);
  if (deflate > 0) check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate)), "cannot enable deflate on " + name);
  Column c;
  c.dataset = must(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                   H5Dclose, "cannot create dataset " + name);
  c.mem_type = mem_type;
  c.row_shape = row_shape;
  return c;
}

void appendRows(Column& c, hsize_t start, hsize_t count, const void* data, const std::string& name) {
  std::vector<hsize_t> new_dims{start + count}, offset{start}, extent{count};
  for (hsize_t d : c.row_shape) {
    new_dims.push_back(d);
    offset.push_back(0);
    extent.push_back(d);
  }
  check(H5Dset_extent(c.dataset.get(), new_dims.data()), "cannot extend " + name);
  Handle file_space(H5Dget_space(c.dataset.get()), H5Sclose);
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, offset.data(), nullptr, extent.data(), nullptr),
        "cannot select rows of " + name);
  Handle mem_space(H5Screate_simple(static_cast<int>(extent.size()), extent.data(), nullptr), H5Sclose);
  check(H5Dwrite(c.dataset.get(), c.mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, data),
        "cannot write " + name + " (disk full?)");
}

void writeSmallArray(hid_t parent, const std::string& name, const std::vector<float>& values,
                     const std::vector<hsize_t>& dims) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle d = must(H5Dcreate2(parent, name.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  H5Dclose, "cannot create " + name);
  check(H5Dwrite(d.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "cannot write " + name);
}

constexpr hsize_t kVectorChunkRows = 1024;
constexpr std::size_t kWriteBufferRows = 64;

}  // namespace

// ---------------------------------------------------------------------------------------------- writer

struct DatasetWriter::Impl {
  std::string path, tmp_path;
  DatasetMetadata meta;
  Handle file;
  Column observations, actions, action_valid, current_position, current_valid, frame_index, split, block;
  hsize_t rows = 0;
  bool finished = false;
  // A few rows are buffered so that the vector columns are not extended one row at a time.
  std::vector<std::uint8_t> b_obs, b_valid, b_cvalid, b_split;
  std::vector<float> b_act, b_cur;
  std::vector<std::int64_t> b_frame;
  std::vector<std::int32_t> b_block;
  std::int64_t train = 0, eval = 0;

  std::size_t buffered() const { return b_frame.size(); }
  void flush() {
    const hsize_t n = buffered();
    if (n == 0) return;
    appendRows(observations, rows, n, b_obs.data(), "observations");
    appendRows(actions, rows, n, b_act.data(), "actions");
    appendRows(action_valid, rows, n, b_valid.data(), "action_valid");
    appendRows(current_position, rows, n, b_cur.data(), "current_position");
    appendRows(current_valid, rows, n, b_cvalid.data(), "current_valid");
    appendRows(frame_index, rows, n, b_frame.data(), "frame_index");
    appendRows(split, rows, n, b_split.data(), "split");
    appendRows(block, rows, n, b_block.data(), "block");
    rows += n;
    for (auto* v : {&b_obs, &b_valid, &b_cvalid, &b_split}) v->clear();
    b_act.clear();
    b_cur.clear();
    b_frame.clear();
    b_block.clear();
  }
};

DatasetWriter::DatasetWriter(const std::string& path, const DatasetMetadata& metadata, int compression_level)
    : impl_(std::make_unique<Impl>()) {
  quietHdf5();
  if (compression_level < 0 || compression_level > 9)
    throw ConfigError("dataset.compression must be 0..9, got " + std::to_string(compression_level));
  if (metadata.joints.empty()) throw ConfigError("a dataset needs at least one joint");
  Impl& m = *impl_;
  m.path = path;
  m.tmp_path = path + ".tmp";
  m.meta = metadata;
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  m.file = must(H5Fcreate(m.tmp_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                m.tmp_path + ": cannot create the dataset file");
  const hsize_t s = static_cast<hsize_t>(metadata.observation_size);
  const hsize_t j = metadata.joints.size();
  const hid_t f = m.file.get();
  m.observations = createColumn(f, "observations", H5T_STD_U8LE, H5T_NATIVE_UINT8, {s, s, 3}, 1, compression_level);
  m.actions = createColumn(f, "actions", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {j, 2}, kVectorChunkRows, 0);
  m.action_valid = createColumn(f, "action_valid", H5T_STD_U8LE, H5T_NATIVE_UINT8, {j}, kVectorChunkRows, 0);
  m.current_position = createColumn(f, "current_position", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {j, 2}, kVectorChunkRows, 0);
  m.current_valid = createColumn(f, "current_valid", H5T_STD_U8LE, H5T_NATIVE_UINT8, {j}, kVectorChunkRows, 0);
  m.frame_index = createColumn(f, "frame_index", H5T_STD_I64LE, H5T_NATIVE_INT64, {}, kVectorChunkRows, 0);
  m.split = createColumn(f, "split", H5T_STD_U8LE, H5T_NATIVE_UINT8, {}, kVectorChunkRows, 0);
  m.block = createColumn(f, "block", H5T_STD_I32LE, H5T_NATIVE_INT32, {}, kVectorChunkRows, 0);
}

DatasetWriter::~DatasetWriter() {
  if (!impl_ || impl_->finished) return;
  impl_->file.reset();
  std::error_code ec;
  fs::remove(impl_->tmp_path, ec);
}

std::int64_t DatasetWriter::rows() const { return static_cast<std::int64_t>(impl_->rows + impl_->buffered()); }

void DatasetWriter::append(const cv::Mat& observation, const FacilitatorMotion& motion, std::int64_t frame_index,
                           bool eval, std::int32_t block) {
  Impl& m = *impl_;
  if (m.finished) throw InputError("dataset writer already finished");
  const int s = m.meta.observation_size;
  if (observation.rows != s || observation.cols != s || observation.type() != CV_8UC3)
    throw InputError("observation must be " + std::to_string(s) + "x" + std::to_string(s) +
                     " 8-bit BGR, got " + std::to_string(observation.cols) + "x" + std::to_string(observation.rows) +
                     " of type " + std::to_string(observation.type()));
  const std::size_t j = m.meta.joints.size();
  if (motion.valid.size() != j || motion.dx.size() != j || motion.current_valid.size() != j)
    throw InputError("motion has " + std::to_string(motion.valid.size()) + " joints, the dataset " + std::to_string(j));
  cv::Mat contiguous = observation.isContinuous() ? observation : observation.clone();
  m.b_obs.insert(m.b_obs.end(), contiguous.data, contiguous.data + contiguous.total() * 3);
  for (std::size_t i = 0; i < j; ++i) {
    m.b_act.push_back(motion.valid[i] ? motion.dx[i] : 0.f);
    m.b_act.push_back(motion.valid[i] ? motion.dy[i] : 0.f);
    m.b_cur.push_back(motion.x[i]);
    m.b_cur.push_back(motion.y[i]);
    m.b_valid.push_back(motion.valid[i] ? 1 : 0);
    m.b_cvalid.push_back(motion.current_valid[i] ? 1 : 0);
  }
  m.b_frame.push_back(frame_index);
  m.b_split.push_back(eval ? 1 : 0);
  m.b_block.push_back(block);
  (eval ? m.eval : m.train) += 1;
  if (m.buffered() >= kWriteBufferRows) m.flush();
}

void DatasetWriter::finish(const ActionNormalization& normalization) {
  Impl& m = *impl_;
  if (m.finished) return;
  m.flush();
  if (m.rows == 0) throw InputError(m.path + ": no (o, a) pair to write; the dataset would be empty");
  const hsize_t j = m.meta.joints.size();
  if (normalization.dims() != 2 * j) throw InputError("normalisation statistics have the wrong size");
  const hid_t f = m.file.get();
  Handle group = must(H5Gcreate2(f, "normalization", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                      "cannot create the normalization group");
  writeSmallArray(group.get(), "action_mean", normalization.mean, {j, 2});
  writeSmallArray(group.get(), "action_std", normalization.std, {j, 2});
  writeNumericAttribute<std::int64_t>(group.get(), "count", H5T_NATIVE_INT64, normalization.count, false);
  group.reset();

  const DatasetMetadata& d = m.meta;
  writeNumericAttribute<std::int64_t>(f, "format_version", H5T_NATIVE_INT64, {d.format_version}, true);
  writeStringAttribute(f, "software_version", d.software_version);
  writeStringAttribute(f, "conditioning", conditioningName(d.conditioning));
  writeNumericAttribute<int>(f, "joints", H5T_NATIVE_INT, d.joints, false);
  writeNumericAttribute<int>(f, "observation_size", H5T_NATIVE_INT, {d.observation_size}, true);
  writeStringAttribute(f, "channel_order", "BGR");
  writeNumericAttribute<int>(f, "image_width", H5T_NATIVE_INT, {d.image_width}, true);
  writeNumericAttribute<int>(f, "image_height", H5T_NATIVE_INT, {d.image_height}, true);
  writeNumericAttribute<double>(f, "fps", H5T_NATIVE_DOUBLE, {d.fps}, true);
  writeStringAttribute(f, "session_name", d.session_name);
  writeStringAttribute(f, "session_folder", d.session_folder);
  writeNumericAttribute<std::uint64_t>(f, "seed", H5T_NATIVE_UINT64, {d.seed}, true);
  writeStringAttribute(f, "build_config", d.build_config);
  writeNumericAttribute<std::int64_t>(f, "block_frames", H5T_NATIVE_INT64, {d.block_frames}, true);
  writeNumericAttribute<double>(f, "eval_fraction", H5T_NATIVE_DOUBLE, {d.eval_fraction}, true);
  writeNumericAttribute<std::int64_t>(f, "train_count", H5T_NATIVE_INT64, {m.train}, true);
  writeNumericAttribute<std::int64_t>(f, "eval_count", H5T_NATIVE_INT64, {m.eval}, true);
  for (Column* c : {&m.observations, &m.actions, &m.action_valid, &m.current_position, &m.current_valid, &m.frame_index,
                    &m.split, &m.block})
    c->dataset.reset();
  check(H5Fflush(f, H5F_SCOPE_GLOBAL), m.tmp_path + ": flush failed (disk full?)");
  m.file.reset();
  fs::rename(m.tmp_path, m.path);
  m.finished = true;
}

// ---------------------------------------------------------------------------------------------- reader

struct DatasetReader::Impl {
  std::string path;
  DatasetMetadata meta;
  ActionNormalization norm;
  Handle file;
  Handle observations;
  std::int64_t rows = 0;
  std::vector<float> actions, current;
  std::vector<std::uint8_t> valid, cvalid, split;
  std::vector<std::int64_t> frame;

  Handle openDataset(const std::string& name, std::vector<hsize_t> expected_row_shape, hsize_t expected_rows,
                     hid_t dapl = H5P_DEFAULT) const {
    if (H5Lexists(file.get(), name.c_str(), H5P_DEFAULT) <= 0)
      throw FormatError(path + ": dataset '" + name + "' is missing; not a diffusion_facilitator dataset?");
    Handle d = must(H5Dopen2(file.get(), name.c_str(), dapl), H5Dclose, path + ": cannot open dataset " + name);
    Handle space(H5Dget_space(d.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    expected_row_shape.insert(expected_row_shape.begin(), expected_rows);
    if (dims != expected_row_shape) throw FormatError(path + ": dataset " + name + " has an unexpected shape");
    return d;
  }

  template <typename T>
  std::vector<T> readAll(const std::string& name, hid_t mem_type, const std::vector<hsize_t>& row_shape) const {
    Handle d = openDataset(name, row_shape, static_cast<hsize_t>(rows));
    std::size_t n = static_cast<std::size_t>(rows);
    for (hsize_t s : row_shape) n *= s;
    std::vector<T> v(n);
    if (n > 0) check(H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
                     path + ": cannot read " + name + " (truncated or corrupt file?)");
    return v;
  }
};

DatasetReader::DatasetReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  quietHdf5();
  Impl& m = *impl_;
  m.path = path;
  if (!fs::is_regular_file(path)) throw FormatError(path + ": dataset file does not exist");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw FormatError(path + ": not an HDF5 file (or truncated)");
  m.file = must(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, path + ": cannot open (truncated or corrupt?)");
  const hid_t f = m.file.get();
  DatasetMetadata& d = m.meta;
  try {
    d.format_version = readNumericAttribute<std::int64_t>(f, path, "format_version", H5T_NATIVE_INT64).at(0);
    if (d.format_version != 1)
      throw FormatError(path + ": dataset format version " + std::to_string(d.format_version) + " is not supported");
    d.software_version = readStringAttribute(f, path, "software_version");
    d.conditioning = parseConditioning(readStringAttribute(f, path, "conditioning"));
    d.joints = readNumericAttribute<int>(f, path, "joints", H5T_NATIVE_INT);
    d.observation_size = readNumericAttribute<int>(f, path, "observation_size", H5T_NATIVE_INT).at(0);
    d.image_width = readNumericAttribute<int>(f, path, "image_width", H5T_NATIVE_INT).at(0);
    d.image_height = readNumericAttribute<int>(f, path, "image_height", H5T_NATIVE_INT).at(0);
    d.fps = readNumericAttribute<double>(f, path, "fps", H5T_NATIVE_DOUBLE).at(0);
    d.session_name = readStringAttribute(f, path, "session_name");
    d.session_folder = readStringAttribute(f, path, "session_folder");
    d.seed = readNumericAttribute<std::uint64_t>(f, path, "seed", H5T_NATIVE_UINT64).at(0);
    d.build_config = readStringAttribute(f, path, "build_config");
    d.block_frames = readNumericAttribute<std::int64_t>(f, path, "block_frames", H5T_NATIVE_INT64).at(0);
    d.eval_fraction = readNumericAttribute<double>(f, path, "eval_fraction", H5T_NATIVE_DOUBLE).at(0);
    d.train_count = readNumericAttribute<std::int64_t>(f, path, "train_count", H5T_NATIVE_INT64).at(0);
    d.eval_count = readNumericAttribute<std::int64_t>(f, path, "eval_count", H5T_NATIVE_INT64).at(0);
  } catch (const ConfigError& e) {
    throw FormatError(path + ": " + e.what());
  } catch (const std::out_of_range&) {
    throw FormatError(path + ": an attribute is empty");
  }
  if (d.joints.empty() || d.observation_size <= 0) throw FormatError(path + ": no joints or no observation size");
  m.rows = d.train_count + d.eval_count;
  const hsize_t j = d.joints.size();
  const hsize_t s = static_cast<hsize_t>(d.observation_size);
  // A bounded chunk cache (a few images) keeps the reader's memory flat whatever the file size.
  Handle dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
  H5Pset_chunk_cache(dapl.get(), 521, 4u << 20, 1.0);
  m.observations = m.openDataset("observations", {s, s, 3}, static_cast<hsize_t>(m.rows), dapl.get());
  m.actions = m.readAll<float>("actions", H5T_NATIVE_FLOAT, {j, 2});
  m.valid = m.readAll<std::uint8_t>("action_valid", H5T_NATIVE_UINT8, {j});
  m.current = m.readAll<float>("current_position", H5T_NATIVE_FLOAT, {j, 2});
  m.cvalid = m.readAll<std::uint8_t>("current_valid", H5T_NATIVE_UINT8, {j});
  m.frame = m.readAll<std::int64_t>("frame_index", H5T_NATIVE_INT64, {});
  m.split = m.readAll<std::uint8_t>("split", H5T_NATIVE_UINT8, {});
  // Statistics.
  for (const char* name : {"normalization/action_mean", "normalization/action_std"})
    if (H5Lexists(f, "normalization", H5P_DEFAULT) <= 0 || H5Lexists(f, name, H5P_DEFAULT) <= 0)
      throw FormatError(path + ": " + name + " is missing");
  auto readStats = [&](const char* name) {
    Handle ds = must(H5Dopen2(f, name, H5P_DEFAULT), H5Dclose, path + ": cannot open " + name);
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    if (H5Sget_simple_extent_npoints(space.get()) != static_cast<hssize_t>(2 * j))
      throw FormatError(path + ": " + name + " has the wrong size");
    std::vector<float> v(2 * j);
    check(H5Dread(ds.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), path + ": cannot read " + name);
    return v;
  };
  m.norm.mean = readStats("normalization/action_mean");
  m.norm.std = readStats("normalization/action_std");
  {
    Handle group = must(H5Gopen2(f, "normalization", H5P_DEFAULT), H5Gclose, path + ": cannot open normalization");
    m.norm.count = H5Aexists(group.get(), "count") > 0
                       ? readNumericAttribute<std::int64_t>(group.get(), path, "count", H5T_NATIVE_INT64)
                       : std::vector<std::int64_t>();
    if (m.norm.count.size() != 2 * j) m.norm.count.assign(2 * j, 0);
  }
  for (float sd : m.norm.std)
    if (!(sd > 0.f)) throw FormatError(path + ": normalisation std must be positive");
}

DatasetReader::~DatasetReader() = default;

const std::string& DatasetReader::path() const { return impl_->path; }
const DatasetMetadata& DatasetReader::metadata() const { return impl_->meta; }
const ActionNormalization& DatasetReader::normalization() const { return impl_->norm; }
std::int64_t DatasetReader::rows() const { return impl_->rows; }

std::vector<std::int64_t> DatasetReader::splitRows(bool eval) const {
  std::vector<std::int64_t> out;
  for (std::int64_t i = 0; i < impl_->rows; ++i)
    if ((impl_->split[static_cast<std::size_t>(i)] != 0) == eval) out.push_back(i);
  return out;
}

DatasetBatch DatasetReader::read(const std::vector<std::int64_t>& rows) const {
  const Impl& m = *impl_;
  const std::size_t j = m.meta.joints.size();
  const hsize_t s = static_cast<hsize_t>(m.meta.observation_size);
  const std::size_t image_bytes = static_cast<std::size_t>(s * s * 3);
  DatasetBatch b;
  b.rows = rows;
  b.observations.resize(rows.size() * image_bytes);
  Handle file_space(H5Dget_space(m.observations.get()), H5Sclose);
  const hsize_t count[4] = {1, s, s, 3};
  Handle mem_space(H5Screate_simple(4, count, nullptr), H5Sclose);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::int64_t r = rows[k];
    if (r < 0 || r >= m.rows)
      throw InputError("dataset row " + std::to_string(r) + " outside 0.." + std::to_string(m.rows - 1));
    const hsize_t start[4] = {static_cast<hsize_t>(r), 0, 0, 0};
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "bad selection");
    check(H5Dread(m.observations.get(), H5T_NATIVE_UINT8, mem_space.get(), file_space.get(), H5P_DEFAULT,
                  b.observations.data() + k * image_bytes),
          m.path + ": cannot read observation row " + std::to_string(r) + " (truncated or corrupt file?)");
    const std::size_t ur = static_cast<std::size_t>(r);
    b.actions.insert(b.actions.end(), m.actions.begin() + ur * j * 2, m.actions.begin() + (ur + 1) * j * 2);
    b.current_position.insert(b.current_position.end(), m.current.begin() + ur * j * 2, m.current.begin() + (ur + 1) * j * 2);
    b.action_valid.insert(b.action_valid.end(), m.valid.begin() + ur * j, m.valid.begin() + (ur + 1) * j);
    b.current_valid.insert(b.current_valid.end(), m.cvalid.begin() + ur * j, m.cvalid.begin() + (ur + 1) * j);
    b.frame_index.push_back(m.frame[ur]);
  }
  return b;
}

}  // namespace diffusion_facilitator
