#include "host/core/hdf5_file.h"

#include <hdf5.h>

#include <algorithm>

#include "host/core/error.h"

namespace oanet {
namespace {

// HDF5 prints its own error stacks by default; we report errors ourselves.
void silence_hdf5() {
  static const bool once = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)once;
}

template <class T>
hid_t native_type();
template <>
hid_t native_type<float>() { return H5T_NATIVE_FLOAT; }
template <>
hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t native_type<std::int64_t>() { return H5T_NATIVE_INT64; }

// Closes an hid_t with the matching H5*close on scope exit.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void make_parent_groups(hid_t file, const std::string& path) {
  for (std::size_t pos = path.find('/', 1); pos != std::string::npos;
       pos = path.find('/', pos + 1)) {
    std::string group = path.substr(0, pos);
    if (group.empty()) continue;
    if (H5Lexists(file, group.c_str(), H5P_DEFAULT) > 0) continue;
    Handle g(H5Gcreate2(file, group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    OANET_CHECK(g.ok(), "cannot create group '", group, "'");
  }
}

}  // namespace

std::string shape_to_string(const std::vector<std::int64_t>& shape) {
  if (shape.empty()) return "scalar";
  std::string out;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) out += "x";
    out += std::to_string(shape[i]);
  }
  return out;
}

Hdf5File::Hdf5File(const std::string& path, Mode mode) : path_(path) {
  silence_hdf5();
  if (mode == Mode::kTruncate) {
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    OANET_CHECK(file_ >= 0, "cannot create HDF5 file '", path,
                "': check that the folder exists and is writable");
    return;
  }
  OANET_CHECK(H5Fis_hdf5(path.c_str()) > 0, "'", path,
              "' does not exist or is not an HDF5 file (empty, truncated or another format)");
  file_ = H5Fopen(path.c_str(), mode == Mode::kRead ? H5F_ACC_RDONLY : H5F_ACC_RDWR, H5P_DEFAULT);
  OANET_CHECK(file_ >= 0, "cannot open HDF5 file '", path, "' (corrupt or truncated?)");
}

Hdf5File::~Hdf5File() {
  if (file_ >= 0) H5Fclose(file_);
}

Hdf5File::Hdf5File(Hdf5File&& other) noexcept : path_(std::move(other.path_)), file_(other.file_) {
  other.file_ = -1;
}

bool Hdf5File::exists(const std::string& object) const {
  if (object == "/") return true;
  // Every prefix must exist for H5Lexists to answer without error.
  for (std::size_t pos = object.find('/', 1); pos != std::string::npos;
       pos = object.find('/', pos + 1)) {
    if (H5Lexists(file_, object.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return H5Lexists(file_, object.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::string> Hdf5File::list(const std::string& group) const {
  OANET_CHECK(exists(group), path_, ": group '", group, "' is missing");
  Handle g(H5Gopen2(file_, group.c_str(), H5P_DEFAULT), H5Gclose);
  OANET_CHECK(g.ok(), path_, ": '", group, "' is not a group");
  H5G_info_t info;
  H5Gget_info(g.get(), &info);
  std::vector<std::string> names;
  names.reserve(info.nlinks);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    ssize_t len = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0,
                                     H5P_DEFAULT);
    std::string name(static_cast<std::size_t>(len), '\0');
    H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), len + 1,
                       H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

std::vector<std::int64_t> Hdf5File::shape(const std::string& dataset) const {
  OANET_CHECK(exists(dataset), path_, ": dataset '", dataset, "' is missing");
  Handle d(H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  OANET_CHECK(d.ok(), path_, ": '", dataset, "' is not a dataset");
  Handle space(H5Dget_space(d.get()), H5Sclose);
  int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return std::vector<std::int64_t>(dims.begin(), dims.end());
}

template <class T>
HostArray<T> Hdf5File::read(const std::string& dataset) const {
  HostArray<T> out;
  out.shape = shape(dataset);
  std::size_t n = 1;
  for (auto d : out.shape) n *= static_cast<std::size_t>(d);
  out.data.resize(n);
  Handle d(H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  Handle type(H5Dget_type(d.get()), H5Tclose);
  H5T_class_t cls = H5Tget_class(type.get());
  OANET_CHECK(cls == H5T_FLOAT || cls == H5T_INTEGER, path_, ": dataset '", dataset,
              "' is not numeric");
  if (n > 0) {
    OANET_CHECK(H5Dread(d.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                        out.data.data()) >= 0,
                path_, ": cannot read dataset '", dataset, "' (file truncated?)");
  }
  return out;
}

template <class T>
HostArray<T> Hdf5File::read(const std::string& dataset,
                            const std::vector<std::int64_t>& expected) const {
  std::vector<std::int64_t> found = shape(dataset);
  OANET_CHECK(found == expected, path_, ": dataset '", dataset, "' has shape ",
              shape_to_string(found), ", expected ", shape_to_string(expected));
  return read<T>(dataset);
}

template <class T>
void Hdf5File::write(const std::string& dataset, const T* data,
                     const std::vector<std::int64_t>& shape) {
  make_parent_groups(file_, dataset);
  if (exists(dataset)) H5Ldelete(file_, dataset.c_str(), H5P_DEFAULT);
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  Handle space(shape.empty() ? H5Screate(H5S_SCALAR)
                             : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
               H5Sclose);
  Handle d(H5Dcreate2(file_, dataset.c_str(), native_type<T>(), space.get(), H5P_DEFAULT,
                      H5P_DEFAULT, H5P_DEFAULT),
           H5Dclose);
  OANET_CHECK(d.ok(), path_, ": cannot create dataset '", dataset, "'");
  OANET_CHECK(H5Dwrite(d.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0,
              path_, ": cannot write dataset '", dataset, "' (disk full?)");
}

bool Hdf5File::has_attribute(const std::string& object, const std::string& name) const {
  return exists(object) &&
         H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::string> Hdf5File::attribute_names(const std::string& object) const {
  OANET_CHECK(exists(object), path_, ": '", object, "' is missing");
  Handle obj(H5Oopen(file_, object.c_str(), H5P_DEFAULT), H5Oclose);
  H5O_info_t info;
  H5Oget_info2(obj.get(), &info, H5O_INFO_NUM_ATTRS);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    ssize_t len = H5Aget_name_by_idx(obj.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0,
                                     H5P_DEFAULT);
    std::string name(static_cast<std::size_t>(len), '\0');
    H5Aget_name_by_idx(obj.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), len + 1,
                       H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

namespace {

template <class T>
T read_numeric_attribute(hid_t file, const std::string& path, const std::string& object,
                         const std::string& name) {
  Handle a(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  OANET_CHECK(a.ok(), path, ": attribute '", name, "' of '", object, "' is missing");
  T value{};
  OANET_CHECK(H5Aread(a.get(), native_type<T>(), &value) >= 0, path, ": attribute '", name,
              "' of '", object, "' is not a number");
  return value;
}

template <class T>
void write_numeric_attribute(hid_t file, const std::string& path, const std::string& object,
                             const std::string& name, T value) {
  if (H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate_by_name(file, object.c_str(), name.c_str(), native_type<T>(), space.get(),
                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  OANET_CHECK(a.ok() && H5Awrite(a.get(), native_type<T>(), &value) >= 0, path,
              ": cannot write attribute '", name, "' of '", object, "'");
}

}  // namespace

double Hdf5File::read_attribute_double(const std::string& object, const std::string& name) const {
  return read_numeric_attribute<double>(file_, path_, object, name);
}

std::int64_t Hdf5File::read_attribute_int(const std::string& object,
                                          const std::string& name) const {
  return read_numeric_attribute<std::int64_t>(file_, path_, object, name);
}

std::string Hdf5File::read_attribute_string(const std::string& object,
                                            const std::string& name) const {
  Handle a(H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  OANET_CHECK(a.ok(), path_, ": attribute '", name, "' of '", object, "' is missing");
  Handle type(H5Aget_type(a.get()), H5Tclose);
  OANET_CHECK(H5Tget_class(type.get()) == H5T_STRING, path_, ": attribute '", name, "' of '",
              object, "' is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {
    char* value = nullptr;
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    // h5py writes UTF-8; HDF5 has no conversion between character sets, so match the file's.
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    OANET_CHECK(H5Aread(a.get(), mem.get(), &value) >= 0, path_, ": cannot read string attribute '",
                name, "' of '", object, "'");
    std::string out = value ? value : "";
    H5free_memory(value);
    return out;
  }
  std::string out(H5Tget_size(type.get()), '\0');
  H5Aread(a.get(), type.get(), out.data());
  out.erase(std::find(out.begin(), out.end(), '\0'), out.end());
  return out;
}

void Hdf5File::write_attribute(const std::string& object, const std::string& name, double value) {
  write_numeric_attribute<double>(file_, path_, object, name, value);
}

void Hdf5File::write_attribute(const std::string& object, const std::string& name,
                               std::int64_t value) {
  write_numeric_attribute<std::int64_t>(file_, path_, object, name, value);
}

void Hdf5File::write_attribute(const std::string& object, const std::string& name,
                               const std::string& value) {
  if (H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1));
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate_by_name(file_, object.c_str(), name.c_str(), type.get(), space.get(),
                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  OANET_CHECK(a.ok() && H5Awrite(a.get(), type.get(), padded.data()) >= 0, path_,
              ": cannot write attribute '", name, "' of '", object, "'");
}

void Hdf5File::create_group(const std::string& group) {
  if (exists(group)) return;
  make_parent_groups(file_, group + "/");  // every prefix of "<group>/", i.e. up to |group|
}

void Hdf5File::flush() {
  OANET_CHECK(H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0, "flushing HDF5 file '", path_,
              "' failed (disk full?)");
}

void Hdf5File::close() {
  const hid_t file = file_;
  file_ = -1;
  OANET_CHECK(H5Fclose(file) >= 0, "closing HDF5 file '", path_, "' failed (disk full?)");
}

template HostArray<float> Hdf5File::read<float>(const std::string&) const;
template HostArray<double> Hdf5File::read<double>(const std::string&) const;
template HostArray<std::int64_t> Hdf5File::read<std::int64_t>(const std::string&) const;
template HostArray<float> Hdf5File::read<float>(const std::string&,
                                                const std::vector<std::int64_t>&) const;
template HostArray<double> Hdf5File::read<double>(const std::string&,
                                                  const std::vector<std::int64_t>&) const;
template void Hdf5File::write<float>(const std::string&, const float*,
                                     const std::vector<std::int64_t>&);
template void Hdf5File::write<double>(const std::string&, const double*,
                                      const std::vector<std::int64_t>&);
template void Hdf5File::write<std::int64_t>(const std::string&, const std::int64_t*,
                                            const std::vector<std::int64_t>&);

}  // namespace oanet
