#include "host/core/hdf5_probe.h"

#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "base/error.h"

namespace oanet {
namespace {

// The child's answers; any other status (a signal, a sanitizer's exit code) is a crash.
constexpr int kVisited = 0;
constexpr int kLibraryError = 17;  // libhdf5 reported an error: the reader in the parent names it

// Bounds of what the child reads, as the readers bound it (host/core/hdf5_file.cpp).
constexpr ssize_t kLongestName = 4096;
constexpr std::size_t kLongestValue = 1 << 20;
constexpr hsize_t kMostChunks = 1 << 20;

// Reads one attribute's value the way the readers do: numbers as double, strings as text.
bool read_attribute(hid_t attribute) {
  const hid_t type = H5Aget_type(attribute), space = H5Aget_space(attribute);
  bool ok = type >= 0 && space >= 0;
  const hssize_t points = ok ? H5Sget_simple_extent_npoints(space) : -1;
  const H5T_class_t cls = ok ? H5Tget_class(type) : H5T_NO_CLASS;
  if (points == 1 && (cls == H5T_INTEGER || cls == H5T_FLOAT)) {
    double value = 0;
    ok = H5Aread(attribute, H5T_NATIVE_DOUBLE, &value) >= 0;
  } else if (points == 1 && cls == H5T_STRING && H5Tis_variable_str(type) > 0) {
    char* value = nullptr;
    const hid_t memory = H5Tcopy(H5T_C_S1);
    ok = memory >= 0 && H5Tset_size(memory, H5T_VARIABLE) >= 0 &&
         H5Tset_cset(memory, H5Tget_cset(type)) >= 0 && H5Aread(attribute, memory, &value) >= 0;
    H5free_memory(value);
    if (memory >= 0) H5Tclose(memory);
  } else if (points == 1 && cls == H5T_STRING) {
    const std::size_t size = H5Tget_size(type);
    std::vector<char> value(size <= kLongestValue ? size : 0);
    ok = !value.empty() && H5Aread(attribute, type, value.data()) >= 0;
  }
  if (type >= 0) H5Tclose(type);
  if (space >= 0) H5Sclose(space);
  return ok;
}

// Every attribute of |object|: its name by index (as Hdf5File::attribute_names asks), then its
// value.
bool visit_attributes(hid_t object, hsize_t count) {
  for (hsize_t i = 0; i < count; ++i) {
    const ssize_t length =
        H5Aget_name_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (length < 0 || length > kLongestName) return false;
    std::vector<char> name(static_cast<std::size_t>(length) + 1);
    if (H5Aget_name_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                           H5P_DEFAULT) != length)
      return false;
    const hid_t attribute =
        H5Aopen_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT);
    const bool ok = attribute >= 0 && read_attribute(attribute);
    if (attribute >= 0) H5Aclose(attribute);
    if (!ok) return false;
  }
  return true;
}

// Every member name of |group| by index (as Hdf5File::list asks).
bool visit_links(hid_t group) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) return false;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t length =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (length < 0 || length > kLongestName) return false;
    std::vector<char> name(static_cast<std::size_t>(length) + 1);
    if (H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                           H5P_DEFAULT) != length ||
        H5Lexists(group, name.data(), H5P_DEFAULT) < 0)
      return false;
  }
  return true;
}

// A dataset's extent, type, creation properties, stored size and chunk index (as the readers'
// shape and size checks ask), without its values.
bool visit_dataset(hid_t dataset) {
  const hid_t space = H5Dget_space(dataset), type = H5Dget_type(dataset);
  const hid_t plist = H5Dget_create_plist(dataset);
  bool ok = space >= 0 && type >= 0 && plist >= 0 && H5Sget_simple_extent_ndims(space) >= 0 &&
            H5Tget_size(type) > 0 && H5Pget_nfilters(plist) >= 0;
  if (ok) (void)H5Dget_storage_size(dataset);
  if (ok && H5Pget_layout(plist) == H5D_CHUNKED) {
    hsize_t chunks = 0;
    ok = H5Dget_num_chunks(dataset, space, &chunks) >= 0;
    for (hsize_t i = 0; ok && i < chunks && i < kMostChunks; ++i) {
      haddr_t address = 0;
      hsize_t size = 0;
      ok = H5Dget_chunk_info(dataset, space, i, nullptr, nullptr, &address, &size) >= 0;
    }
  }
  if (plist >= 0) H5Pclose(plist);
  if (type >= 0) H5Tclose(type);
  if (space >= 0) H5Sclose(space);
  return ok;
}

herr_t visit_object(hid_t root, const char* name, const H5O_info_t* info, void*) {
  const hid_t object = H5Oopen(root, name, H5P_DEFAULT);
  bool ok = object >= 0 && visit_attributes(object, info->num_attrs);
  if (ok && info->type == H5O_TYPE_GROUP) ok = visit_links(object);
  if (ok && info->type == H5O_TYPE_DATASET) ok = visit_dataset(object);
  if (object >= 0) H5Oclose(object);
  return ok ? 0 : -1;
}

// The child: every object of |path| visited; kVisited or kLibraryError.
int visit_file(const char* path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path) <= 0) return kLibraryError;
  const hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return kLibraryError;
  const herr_t visited = H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, visit_object, nullptr,
                                   H5O_INFO_BASIC | H5O_INFO_NUM_ATTRS);
  return visited >= 0 ? kVisited : kLibraryError;
}

}  // namespace

void probe_hdf5_in_child(const std::string& path) {
  const pid_t child = ::fork();
  OANET_CHECK(child >= 0, "cannot check '", path, "' before reading it: fork failed (",
              std::strerror(errno), ")");
  if (child == 0) {
    // The parent's handlers must not answer the child's crash or its alarm.
    for (int signal : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT, SIGALRM})
      ::signal(signal, SIG_DFL);
    ::alarm(kProbeSeconds);
    ::_exit(visit_file(path.c_str()));  // no exit handlers: the parent's HDF5 state is not closed
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0)
    OANET_CHECK(errno == EINTR, "cannot check '", path, "' before reading it: waitpid failed (",
                std::strerror(errno), ")");
  if (WIFEXITED(status) &&
      (WEXITSTATUS(status) == kVisited || WEXITSTATUS(status) == kLibraryError))
    return;
  OANET_CHECK(!(WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM), "'", path,
              "': the HDF5 library did not finish parsing it in ", kProbeSeconds,
              " s (a loop in a corrupt or crafted file); restore the file from a copy or write "
              "it again");
  throw Error(detail::concat(
      "'", path, "': the HDF5 library crashed parsing it (",
      WIFSIGNALED(status)
          ? detail::concat("signal ", WTERMSIG(status), ", ", strsignal(WTERMSIG(status)))
          : detail::concat("exit status ", WEXITSTATUS(status)),
      ", in a child process checking the file); the file is corrupt or crafted: restore it "
      "from a copy or write it again"));
}

}  // namespace oanet
