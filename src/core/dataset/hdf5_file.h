// The HDF5 C API made safe to use from C++: owned identifiers, checked calls that throw FormatError (a failed
// write says why), string and numeric attributes, appendable chunked columns and fixed arrays, each dataset
// with a Fletcher-32 checksum. General helpers only: the dataset's schema (its columns and attributes) is
// hdf5_dataset.cpp's. Private to the dataset module.
#pragma once

#include <cerrno>
#include <cstddef>
#include <string>
#include <vector>

#include <hdf5.h>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace hdf5 {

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

// HDF5 prints an error stack to stderr by default; the core reports through exceptions instead.
void quietHdf5();

void check(herr_t status, const std::string& what);

// A failed write says why when errno does (a full disk, a read-only file system, a file-size limit).
void checkWrite(herr_t status, const std::string& what);

// Every dataset carries a Fletcher-32 checksum per chunk, which HDF5 verifies on each read: a flipped byte
// in the stored data is a read error (FormatError), never a silently wrong number. (The file's metadata,
// attributes included, has checksums of its own in the 1.10 object-header format, see createFile.)
void addChecksum(hid_t dcpl, const std::string& name);

Handle must(hid_t id, herr_t (*closer)(hid_t), const std::string& what);

// A UTF-8 string of variable length.
Handle stringType();

void writeStringAttribute(hid_t obj, const std::string& name, const std::string& value);

template <typename T>
void writeNumericAttribute(hid_t obj, const std::string& name, hid_t type, const std::vector<T>& values, bool scalar) {
  const hsize_t n = values.size();
  Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle attr = must(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                     "cannot create attribute " + name);
  check(H5Awrite(attr.get(), type, values.data()), "cannot write attribute " + name);
}

// Throws FormatError naming `file` and the attribute when it is missing.
Handle openAttribute(hid_t obj, const std::string& file, const std::string& name);

std::string readStringAttribute(hid_t obj, const std::string& file, const std::string& name);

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

// deflate: 0 (none) to 9; every chunk carries its checksum.
Column createColumn(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type,
                    const std::vector<hsize_t>& row_shape, hsize_t chunk_rows, int deflate);

void appendRows(Column& c, hsize_t start, hsize_t count, const void* data, const std::string& name);

// A fixed-shape dataset written in one go from memory.
template <typename T>
void writeArray(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type, const std::vector<T>& values,
                const std::vector<hsize_t>& dims) {
  std::size_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (values.size() != n)
    throw InputError("dataset column " + name + " has " + std::to_string(values.size()) + " values, expected " +
                     std::to_string(n));
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  // One chunk of the whole array, for its checksum (an empty array cannot be chunked, and has no data).
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (n > 0) {
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(dims.size()), dims.data()), "cannot set chunking of " + name);
    addChecksum(dcpl.get(), name);
  }
  Handle d = must(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                  H5Dclose, "cannot create " + name);
  errno = 0;
  if (n > 0)
    checkWrite(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "cannot write " + name);
}

}  // namespace hdf5
}  // namespace diffusion_facilitator
