#include "host/core/append_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/error.h"

namespace oanet {

AppendFile::AppendFile(std::string path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  OANET_CHECK(fd_ >= 0, "cannot append to '", path_, "': ", std::strerror(errno));
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::append(std::string_view line) {
  struct stat before {};
  OANET_CHECK(::fstat(fd_, &before) == 0, "cannot append to '", path_, "': ",
              std::strerror(errno));
  const ssize_t written = ::write(fd_, line.data(), line.size());
  if (written == static_cast<ssize_t>(line.size())) return;
  const int error = written < 0 ? errno : ENOSPC;  // a short write: the disk filled up
  // Cut a partial line back off; should even that fail, the reader reports the torn line.
  if (written > 0) static_cast<void>(::ftruncate(fd_, before.st_size));
  throw Error(detail::concat("cannot append to '", path_, "': ", std::strerror(error)));
}

}  // namespace oanet
