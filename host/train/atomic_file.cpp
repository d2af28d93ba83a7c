#include "host/train/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "host/core/error.h"

namespace oanet {
namespace {

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  OANET_CHECK(fd >= 0, "cannot open ", path, " to flush it: ", std::strerror(errno));
  const int rc = ::fsync(fd);
  const int fsync_errno = errno;
  ::close(fd);
  OANET_CHECK(rc == 0, "flushing ", path, " to disk failed: ", std::strerror(fsync_errno));
}

}  // namespace

std::string temporary_path_for(const std::string& path) { return path + ".tmp"; }

void commit_temporary_file(const std::string& temporary, const std::string& path) {
  fsync_path(temporary, O_RDONLY);
  OANET_CHECK(std::rename(temporary.c_str(), path.c_str()) == 0, "cannot rename ", temporary,
              " to ", path, ": ", std::strerror(errno));
  // The rename itself is durable once the folder entry is on disk.
  std::string folder = std::filesystem::path(path).parent_path().string();
  fsync_path(folder.empty() ? "." : folder, O_RDONLY | O_DIRECTORY);
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  const std::string temporary = temporary_path_for(path);
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  OANET_CHECK(file, "cannot create ", temporary, ": ", std::strerror(errno));
  const bool written = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  const bool closed = std::fclose(file) == 0;
  OANET_CHECK(written && closed, "writing ", temporary, " failed (disk full?)");
  commit_temporary_file(temporary, path);
}

}  // namespace oanet
