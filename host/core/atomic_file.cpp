#include "host/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "host/core/error.h"

namespace oanet {
namespace {

// fsync of |path| opened with |flags|: a file's data, or a folder's entries after a rename.
void sync_to_disk(const std::string& path, int flags, const std::string& target) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  OANET_CHECK(fd >= 0, "cannot write '", target, "': opening '", path,
              "' to flush it failed: ", std::strerror(errno));
  int error = ::fsync(fd) == 0 ? 0 : errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  OANET_CHECK(error == 0, "cannot write '", target, "': flushing '", path,
              "' to disk failed: ", std::strerror(error));
}

// Writes |contents| to a new file at |temporary| and closes it; the first failure is reported.
void write_and_close(const std::string& temporary, std::string_view contents,
                     const std::string& target) {
  std::FILE* out = std::fopen(temporary.c_str(), "wb");
  OANET_CHECK(out, "cannot write '", target, "': creating '", temporary,
              "' failed: ", std::strerror(errno));
  int error = std::fwrite(contents.data(), 1, contents.size(), out) == contents.size() ? 0 : errno;
  if (std::fclose(out) != 0 && error == 0) error = errno;  // fclose flushes the buffer
  OANET_CHECK(error == 0, "cannot write '", target, "': writing '", temporary,
              "' failed: ", std::strerror(error));
}

}  // namespace

AtomicFile::AtomicFile(std::string target)
    : target_(std::move(target)), temporary_(target_ + ".tmp") {}

void AtomicFile::commit() {
  sync_to_disk(temporary_, O_RDONLY, target_);
  OANET_CHECK(std::rename(temporary_.c_str(), target_.c_str()) == 0, "cannot write '", target_,
              "': renaming '", temporary_, "' over it failed: ", std::strerror(errno));
  committed_ = true;
  // The rename itself is durable once the folder's entry is on disk.
  const std::string folder = std::filesystem::absolute(target_).parent_path().string();
  sync_to_disk(folder, O_RDONLY | O_DIRECTORY, target_);
}

void AtomicFile::abandon() noexcept {
  if (!committed_) std::remove(temporary_.c_str());  // absent when nothing was written yet
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  AtomicFile file(path);
  write_and_close(file.temporary(), contents, path);
  file.commit();
}

}  // namespace oanet
