#include "tests/support/hdf5_craft.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>

#include "host/core/hdf5_checksum.h"

namespace oanet::test {
namespace {

// The file open read-write for one change; closed (and checked) on scope exit.
class CraftedFile {
 public:
  explicit CraftedFile(const std::string& path) : path_(path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    file_ = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (file_ < 0) ADD_FAILURE() << "cannot open " << path << " to craft it";
  }
  // A crafted file keeps a valid checksum, as an attacker's would: the readers' own checks are
  // what the tests reach.
  ~CraftedFile() {
    if (file_ >= 0 && H5Fclose(file_) < 0) ADD_FAILURE() << "cannot close crafted " << path_;
    try {
      restamp_checksum(path_);
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
  }
  CraftedFile(const CraftedFile&) = delete;
  CraftedFile& operator=(const CraftedFile&) = delete;
  hid_t get() const { return file_; }

 private:
  std::string path_;
  hid_t file_ = -1;
};

void check(herr_t status, const std::string& what) {
  if (status < 0) ADD_FAILURE() << "crafting failed: " << what;
}

void replace_attribute(const std::string& path, const std::string& object,
                       const std::string& name, hid_t type, hid_t space, const void* data) {
  CraftedFile file(path);
  if (H5Aexists_by_name(file.get(), object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    check(H5Adelete_by_name(file.get(), object.c_str(), name.c_str(), H5P_DEFAULT),
          "delete " + object + " " + name);
  const hid_t a = H5Acreate_by_name(file.get(), object.c_str(), name.c_str(), type, space,
                                    H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(a, "create " + object + " " + name);
  check(H5Awrite(a, type, data), "write " + object + " " + name);
  H5Aclose(a);
}

hid_t vector_space(std::size_t n) {
  const hsize_t dims[1] = {n};
  return H5Screate_simple(1, dims, nullptr);
}

void replace_dataset(hid_t file, const std::string& dataset, hid_t space, hid_t plist) {
  if (H5Lexists(file, dataset.c_str(), H5P_DEFAULT) > 0)
    check(H5Ldelete(file, dataset.c_str(), H5P_DEFAULT), "delete " + dataset);
  const hid_t d = H5Dcreate2(file, dataset.c_str(), H5T_NATIVE_FLOAT, space, H5P_DEFAULT, plist,
                             H5P_DEFAULT);
  check(d, "create " + dataset);
  H5Dclose(d);
}

}  // namespace

void set_array_attribute(const std::string& path, const std::string& object,
                         const std::string& name, const std::vector<double>& values) {
  const hid_t space = vector_space(values.size());
  replace_attribute(path, object, name, H5T_NATIVE_DOUBLE, space, values.data());
  H5Sclose(space);
}

void set_string_array_attribute(const std::string& path, const std::string& object,
                                const std::string& name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const std::string& v : values) width = std::max(width, v.size());
  std::string packed(width * values.size(), '\0');
  for (std::size_t i = 0; i < values.size(); ++i) packed.replace(i * width, values[i].size(), values[i]);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, width);
  const hid_t space = vector_space(values.size());
  replace_attribute(path, object, name, type, space, packed.data());
  H5Sclose(space);
  H5Tclose(type);
}

void set_double_attribute(const std::string& path, const std::string& object,
                          const std::string& name, double value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  replace_attribute(path, object, name, H5T_NATIVE_DOUBLE, space, &value);
  H5Sclose(space);
}

void set_int_attribute(const std::string& path, const std::string& object,
                       const std::string& name, std::int64_t value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  replace_attribute(path, object, name, H5T_NATIVE_INT64, space, &value);
  H5Sclose(space);
}

void set_string_attribute(const std::string& path, const std::string& object,
                          const std::string& name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(value.size(), 1));
  const hid_t space = H5Screate(H5S_SCALAR);
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  replace_attribute(path, object, name, type, space, padded.data());
  H5Sclose(space);
  H5Tclose(type);
}

void set_declared_dataset(const std::string& path, const std::string& dataset,
                          const std::vector<std::uint64_t>& dims) {
  CraftedFile file(path);
  std::vector<hsize_t> d(dims.begin(), dims.end()), chunk(dims.size(), 1);
  const hid_t space = H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  check(H5Pset_chunk(plist, static_cast<int>(chunk.size()), chunk.data()), "chunk " + dataset);
  replace_dataset(file.get(), dataset, space, plist);
  H5Pclose(plist);
  H5Sclose(space);
}

void set_float_dataset(const std::string& path, const std::string& dataset,
                       const std::vector<std::uint64_t>& shape, const std::vector<float>& values) {
  CraftedFile file(path);
  std::vector<hsize_t> d(shape.begin(), shape.end());
  const hid_t space = H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
  replace_dataset(file.get(), dataset, space, H5P_DEFAULT);
  const hid_t set = H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT);
  check(H5Dwrite(set, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
        "write " + dataset);
  H5Dclose(set);
  H5Sclose(space);
}

void set_dataset_element(const std::string& path, const std::string& dataset, std::size_t index,
                         double value) {
  CraftedFile file(path);
  const hid_t set = H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT);
  check(set, "open " + dataset);
  const hid_t space = H5Dget_space(set);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<double> values(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  check(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
        "read " + dataset);
  if (index >= values.size()) ADD_FAILURE() << dataset << " has no element " << index;
  else values[index] = value;
  check(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
        "write " + dataset);
  H5Sclose(space);
  H5Dclose(set);
}

}  // namespace oanet::test
