#include "core/dataset/hdf5_file.h"

#include "diffusion_facilitator/core/config/output_path.h"

namespace diffusion_facilitator {
namespace hdf5 {

void quietHdf5() {
  // HDF5 prints an error stack to stderr by default; the core reports through exceptions instead.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw FormatError(what);
}

void checkWrite(herr_t status, const std::string& what) {
  if (status < 0) throw FormatError(what + writeFailureHint(errno));
}

void addChecksum(hid_t dcpl, const std::string& name) {
  check(H5Pset_fletcher32(dcpl), "cannot enable the checksum of " + name);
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
  if (deflate > 0)
    check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate)), "cannot enable deflate on " + name);
  addChecksum(dcpl.get(), name);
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
  errno = 0;
  checkWrite(H5Dwrite(c.dataset.get(), c.mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, data),
             "cannot write " + name);
}

}  // namespace hdf5
}  // namespace diffusion_facilitator
