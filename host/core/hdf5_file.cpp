#include "host/core/hdf5_file.h"

#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "base/atomic_file.h"
#include "base/error.h"
#include "host/core/hdf5_checksum.h"
#include "host/core/memory_limit.h"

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
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle& operator=(Handle&&) = delete;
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

// A name of an object's member (link or attribute) as HDF5 reports it: a negative length is an
// error of a corrupt file, and a name longer than this is no name this project reads.
constexpr ssize_t kLongestName = 4096;
// The longest fixed-length text attribute read (metadata notes, a format name).
constexpr std::size_t kLongestText = 1 << 20;

std::string checked_name(ssize_t length, const std::string& path, const std::string& object,
                         hsize_t index, const char* what) {
  OANET_CHECK(length >= 0 && length <= kLongestName, path, ": the name of ", what, " ", index,
              " of '", object, "' cannot be read (the file is corrupt)");
  return std::string(static_cast<std::size_t>(length), '\0');
}

// The number of values of |shape|, or an error when the product does not fit 64 bits.
std::uint64_t value_count(const std::vector<std::int64_t>& shape, const std::string& path,
                          const std::string& dataset) {
  std::uint64_t n = 1;
  for (std::int64_t d : shape) {
    OANET_CHECK(d >= 0 && (d == 0 || n <= std::numeric_limits<std::uint64_t>::max() /
                                             static_cast<std::uint64_t>(d)),
                path, ": dataset '", dataset, "' declares the impossible shape ",
                shape_to_string(shape), " (the file is corrupt)");
    n *= static_cast<std::uint64_t>(d);
  }
  return n;
}

// A dataset is read only when the file holds what it declares (unless compressed) and the
// values fit the machine's memory (a 35 KB file can declare 2e9 points).
void check_declared_size(hid_t dataset, hid_t stored_type, const std::string& path,
                         const std::string& name, const std::vector<std::int64_t>& shape,
                         std::size_t value_bytes) {
  const std::uint64_t n = value_count(shape, path, name);
  const std::uint64_t limit = physical_memory_bytes();
  OANET_CHECK(n <= limit / value_bytes, path, ": dataset '", name, "' declares shape ",
              shape_to_string(shape), " = ", n, " values (", n, " x ", value_bytes,
              " bytes), more than the ", limit, " bytes of memory of this machine");
  Handle plist(H5Dget_create_plist(dataset), H5Pclose);
  OANET_CHECK(plist.ok(), path, ": dataset '", name, "' has no readable creation properties");
  if (H5Pget_nfilters(plist.get()) != 0) return;  // compressed: any stored size is plausible
  const std::uint64_t stored_value = H5Tget_size(stored_type);
  const std::uint64_t stored = H5Dget_storage_size(dataset);
  OANET_CHECK(stored_value > 0 && stored / stored_value >= n, path, ": dataset '", name,
              "' declares shape ", shape_to_string(shape), " = ", n, " values (",
              n * stored_value, " bytes) but the file stores ", stored,
              " bytes of it (truncated or crafted)");
}

// An attribute holds one value (a scalar, or a one-element array as h5py may write it):
// H5Aread writes every element, so reading an array into one value would overflow it.
void check_single_value(hid_t attribute, const std::string& path, const std::string& object,
                        const std::string& name) {
  Handle space(H5Aget_space(attribute), H5Sclose);
  const hssize_t points = space.ok() ? H5Sget_simple_extent_npoints(space.get()) : -1;
  OANET_CHECK(points == 1, path, ": attribute '", name, "' of '", object, "' holds ", points,
              " elements, expected one value");
}

// Growth step of an in-memory file being written.
constexpr std::size_t kMemoryIncrement = 1 << 20;

// The bytes of the in-memory |file|, everything written so far flushed into them, after room for
// its user block: HDF5's image leaves the user block out, and its superblock records the block
// (the addresses are relative to the end of it).
std::vector<char> file_image(hid_t file, const std::string& path) {
  OANET_CHECK(H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0, "flushing the in-memory HDF5 file for '",
              path, "' failed");
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  OANET_CHECK(size > 0, "the in-memory HDF5 file for '", path, "' has no image");
  std::vector<char> image(kChecksumBlockBytes + static_cast<std::size_t>(size));
  OANET_CHECK(H5Fget_file_image(file, image.data() + kChecksumBlockBytes,
                                static_cast<std::size_t>(size)) == size,
              "copying the in-memory HDF5 file for '", path, "' failed");
  return image;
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
    // In memory until close(): HDF5 then never meets a full disk. When its own writes failed
    // (ENOSPC), its handles stayed open on a torn file and its exit handler crashed.
    Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    OANET_CHECK(access.ok() && H5Pset_fapl_core(access.get(), kMemoryIncrement, false) >= 0,
                "cannot set up the in-memory HDF5 file for '", path, "'");
    // The user block holds the checksum close() writes (host/core/hdf5_checksum.h).
    Handle creation(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    OANET_CHECK(creation.ok() && H5Pset_userblock(creation.get(), kChecksumBlockBytes) >= 0,
                "cannot set up the in-memory HDF5 file for '", path, "'");
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, creation.get(), access.get());
    OANET_CHECK(file_ >= 0, "cannot create the in-memory HDF5 file for '", path, "'");
    in_memory_ = true;
    return;
  }
  // Before libhdf5 parses a byte: the checksum of a file oanet-vk wrote (the readers of files
  // without one read them in a child process first: host/core/hdf5_probe.h).
  verify_checksum(path);
  OANET_CHECK(H5Fis_hdf5(path.c_str()) > 0, "'", path,
              "' does not exist or is not an HDF5 file (empty, truncated or another format)");
  file_ = H5Fopen(path.c_str(), mode == Mode::kRead ? H5F_ACC_RDONLY : H5F_ACC_RDWR, H5P_DEFAULT);
  OANET_CHECK(file_ >= 0, "cannot open HDF5 file '", path, "' (corrupt or truncated?)");
  in_place_ = mode == Mode::kReadWrite;
}

Hdf5File::~Hdf5File() {
  if (file_ < 0) return;
  H5Fclose(file_);
  try {
    if (in_place_) restamp_checksum(path_);
  } catch (const Error&) {  // the next open reports the stale checksum, naming the file
  }
}

Hdf5File::Hdf5File(Hdf5File&& other) noexcept
    : path_(std::move(other.path_)),
      file_(other.file_),
      in_memory_(other.in_memory_),
      in_place_(other.in_place_) {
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
  OANET_CHECK(H5Gget_info(g.get(), &info) >= 0, path_, ": the members of group '", group,
              "' cannot be read (the file is corrupt)");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr,
                                           0, H5P_DEFAULT);
    std::string name = checked_name(len, path_, group, i, "member");
    OANET_CHECK(H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                                   static_cast<std::size_t>(len) + 1, H5P_DEFAULT) == len,
                path_, ": the name of member ", i, " of '", group,
                "' cannot be read (the file is corrupt)");
    names.push_back(name);
  }
  return names;
}

std::vector<std::int64_t> Hdf5File::shape(const std::string& dataset) const {
  OANET_CHECK(exists(dataset), path_, ": dataset '", dataset, "' is missing");
  Handle d(H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  OANET_CHECK(d.ok(), path_, ": '", dataset, "' is not a dataset");
  Handle space(H5Dget_space(d.get()), H5Sclose);
  const H5S_class_t kind = space.ok() ? H5Sget_simple_extent_type(space.get()) : H5S_NO_CLASS;
  OANET_CHECK(kind == H5S_SCALAR || kind == H5S_SIMPLE, path_, ": dataset '", dataset,
              "' has no readable extent (an empty dataspace, or the file is corrupt)");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  OANET_CHECK(rank >= 0 && rank <= H5S_MAX_RANK, path_, ": dataset '", dataset,
              "' has no readable rank (the file is corrupt)");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  OANET_CHECK(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) == rank, path_,
              ": dataset '", dataset, "' has no readable extent (the file is corrupt)");
  std::vector<std::int64_t> shape;
  for (hsize_t d : dims) {
    OANET_CHECK(d <= static_cast<hsize_t>(std::numeric_limits<std::int64_t>::max()), path_,
                ": dataset '", dataset, "' declares an extent of ", d, " (the file is corrupt)");
    shape.push_back(static_cast<std::int64_t>(d));
  }
  return shape;
}

template <class T>
HostArray<T> Hdf5File::read(const std::string& dataset) const {
  HostArray<T> out;
  out.shape = shape(dataset);
  Handle d(H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  OANET_CHECK(d.ok(), path_, ": '", dataset, "' is not a dataset");
  Handle type(H5Dget_type(d.get()), H5Tclose);
  const H5T_class_t cls = type.ok() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  OANET_CHECK(cls == H5T_FLOAT || cls == H5T_INTEGER, path_, ": dataset '", dataset,
              "' is not numeric");
  check_declared_size(d.get(), type.get(), path_, dataset, out.shape, sizeof(T));
  const auto n = static_cast<std::size_t>(value_count(out.shape, path_, dataset));
  out.data.resize(n);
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
  OANET_CHECK(obj.ok() && H5Oget_info2(obj.get(), &info, H5O_INFO_NUM_ATTRS) >= 0, path_,
              ": the attributes of '", object, "' cannot be read (the file is corrupt)");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    const ssize_t len = H5Aget_name_by_idx(obj.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i,
                                           nullptr, 0, H5P_DEFAULT);
    std::string name = checked_name(len, path_, object, i, "attribute");
    OANET_CHECK(H5Aget_name_by_idx(obj.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                                   static_cast<std::size_t>(len) + 1, H5P_DEFAULT) == len,
                path_, ": the name of attribute ", i, " of '", object,
                "' cannot be read (the file is corrupt)");
    names.push_back(name);
  }
  return names;
}

namespace {

// The attribute |name| of |object|, open, after checking it holds one value.
Handle open_single_attribute(hid_t file, const std::string& path, const std::string& object,
                             const std::string& name) {
  Handle a(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  OANET_CHECK(a.ok(), path, ": attribute '", name, "' of '", object, "' is missing");
  check_single_value(a.get(), path, object, name);
  return a;
}

// The class of the stored type of a numeric attribute; anything else is an error.
H5T_class_t numeric_class(hid_t attribute, const std::string& path, const std::string& object,
                          const std::string& name) {
  Handle type(H5Aget_type(attribute), H5Tclose);
  const H5T_class_t cls = type.ok() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  OANET_CHECK(cls == H5T_INTEGER || cls == H5T_FLOAT, path, ": attribute '", name, "' of '",
              object, "' is not a number");
  return cls;
}

template <class T>
T read_one_value(hid_t attribute, hid_t memory_type, const std::string& path,
                 const std::string& object, const std::string& name) {
  T value{};
  OANET_CHECK(H5Aread(attribute, memory_type, &value) >= 0, path, ": attribute '", name,
              "' of '", object, "' cannot be read as a number");
  return value;
}

double read_double_attribute(hid_t file, const std::string& path, const std::string& object,
                             const std::string& name) {
  Handle a = open_single_attribute(file, path, object, name);
  numeric_class(a.get(), path, object, name);
  return read_one_value<double>(a.get(), H5T_NATIVE_DOUBLE, path, object, name);
}

// An integer stored as any integer type, or as a float that holds an integer exactly; HDF5's
// own conversion would truncate 8.7 to 8 and clip 2^64 - 1.
std::int64_t read_integer_attribute(hid_t file, const std::string& path,
                                    const std::string& object, const std::string& name) {
  Handle a = open_single_attribute(file, path, object, name);
  if (numeric_class(a.get(), path, object, name) == H5T_FLOAT) {
    const double value = read_one_value<double>(a.get(), H5T_NATIVE_DOUBLE, path, object, name);
    OANET_CHECK(std::isfinite(value) && value == std::trunc(value) && std::abs(value) < 0x1p63,
                path, ": attribute '", name, "' of '", object, "' is ", value,
                ", not an integer");
    return static_cast<std::int64_t>(value);
  }
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_sign(type.get()) == H5T_SGN_NONE) {
    const auto value = read_one_value<std::uint64_t>(a.get(), H5T_NATIVE_UINT64, path, object,
                                                     name);
    OANET_CHECK(value <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()),
                path, ": attribute '", name, "' of '", object, "' is ", value,
                ", out of the range of a 64-bit integer");
    return static_cast<std::int64_t>(value);
  }
  return read_one_value<std::int64_t>(a.get(), H5T_NATIVE_INT64, path, object, name);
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
  return read_double_attribute(file_, path_, object, name);
}

std::int64_t Hdf5File::read_attribute_int(const std::string& object,
                                          const std::string& name) const {
  return read_integer_attribute(file_, path_, object, name);
}

std::string Hdf5File::read_attribute_string(const std::string& object,
                                            const std::string& name) const {
  Handle a = open_single_attribute(file_, path_, object, name);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  OANET_CHECK(type.ok() && H5Tget_class(type.get()) == H5T_STRING, path_, ": attribute '", name, "' of '",
              object, "' is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {
    char* value = nullptr;
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    // h5py writes UTF-8; HDF5 has no conversion between character sets, so match the file's.
    OANET_CHECK(mem.ok() && H5Tset_size(mem.get(), H5T_VARIABLE) >= 0 &&
                    H5Tset_cset(mem.get(), H5Tget_cset(type.get())) >= 0 &&
                    H5Aread(a.get(), mem.get(), &value) >= 0,
                path_, ": cannot read string attribute '", name, "' of '", object, "'");
    std::string out = value ? value : "";
    H5free_memory(value);
    return out;
  }
  const std::size_t size = H5Tget_size(type.get());
  OANET_CHECK(size > 0 && size <= kLongestText, path_, ": string attribute '", name, "' of '",
              object, "' declares ", size, " bytes (at most ", kLongestText, " are read)");
  std::string out(size, '\0');
  OANET_CHECK(H5Aread(a.get(), type.get(), out.data()) >= 0, path_,
              ": cannot read string attribute '", name, "' of '", object, "'");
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
  if (!in_memory_) {
    OANET_CHECK(H5Fclose(file) >= 0, "closing HDF5 file '", path_, "' failed");
    if (in_place_) restamp_checksum(path_);
    return;
  }
  std::vector<char> image;
  try {
    image = file_image(file, path_);
  } catch (const Error&) {
    H5Fclose(file);
    throw;
  }
  OANET_CHECK(H5Fclose(file) >= 0, "closing the in-memory HDF5 file for '", path_, "' failed");
  stamp_checksum(image);
  write_new_file(path_, std::string_view(image.data(), image.size()), path_);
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
