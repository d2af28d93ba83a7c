#include "base/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "base/error.h"

namespace oanet {
namespace {

// The temporaries of the AtomicFiles alive, where a signal handler can reach them: fixed
// storage (no allocation in a handler), claimed and released with atomics.
struct PendingTemporary {
  std::atomic<bool> used{false};
  char path[4096] = {};
};
std::array<PendingTemporary, 8> pending;

int claim_slot(const std::string& path) {
  if (path.size() >= sizeof(pending[0].path)) return -1;
  for (std::size_t i = 0; i < pending.size(); ++i) {
    bool expected = false;
    if (!pending[i].used.compare_exchange_strong(expected, true)) continue;
    std::memcpy(pending[i].path, path.c_str(), path.size() + 1);
    return static_cast<int>(i);
  }
  return -1;  // more writers at once than slots: that temporary is not removed by a signal
}

void release_slot(int slot) {
  if (slot >= 0) pending[static_cast<std::size_t>(slot)].used.store(false);
}

// Whether this commit is the one OANET_FAULT_COMMIT names.
bool injected_fault() {
  static const long target = [] {
    const char* value = std::getenv(kFaultCommitVariable);
    return value ? std::strtol(value, nullptr, 10) : 0L;
  }();
  static std::atomic<long> commits{0};
  return target > 0 && ++commits == target;
}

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

// The temporary of |target| for |writers| (see Writers).
std::string temporary_of(const std::string& target, Writers writers) {
  if (writers == Writers::kOneProcess) return target + ".tmp";
  static std::atomic<unsigned long> made{0};
  return target + "." + std::to_string(::getpid()) + "-" + std::to_string(++made) + ".tmp";
}

// Whether an existing |target| that is not a regular file is written in place (a character
// device or FIFO); anything else that is not one is refused.
bool written_in_place(const std::string& target) {
  struct stat info {};
  if (::stat(target.c_str(), &info) != 0 || S_ISREG(info.st_mode)) return false;
  OANET_CHECK(S_ISCHR(info.st_mode) || S_ISFIFO(info.st_mode), "cannot write '", target,
              "': it is ",
              S_ISDIR(info.st_mode)   ? "a folder"
              : S_ISBLK(info.st_mode) ? "a block device"
                                      : "neither a file, a character device nor a FIFO",
              "; name a file to write");
  return true;
}

// A fresh file in the temporary folder, for a target written in place.
std::string fresh_temporary(const std::string& target) {
  std::string path = (std::filesystem::temp_directory_path() / "oanet-output-XXXXXX").string();
  const int fd = ::mkstemp(path.data());
  OANET_CHECK(fd >= 0, "cannot write '", target, "': creating a temporary file in '",
              std::filesystem::temp_directory_path().string(), "' failed: ", std::strerror(errno));
  ::close(fd);
  return path;
}

// The bytes of |temporary| written through to the existing |target|, every write checked (a
// /dev/full says ENOSPC).
void copy_in_place(const std::string& temporary, const std::string& target) {
  std::FILE* in = std::fopen(temporary.c_str(), "rb");
  OANET_CHECK(in, "cannot write '", target, "': reading back '", temporary,
              "' failed: ", std::strerror(errno));
  const int out = ::open(target.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  int error = out >= 0 ? 0 : errno;
  char buffer[1 << 16];
  for (std::size_t n; error == 0 && (n = std::fread(buffer, 1, sizeof buffer, in)) > 0;)
    for (std::size_t done = 0; error == 0 && done < n;) {
      const ssize_t wrote = ::write(out, buffer + done, n - done);
      if (wrote < 0 && errno != EINTR) error = errno;
      if (wrote > 0) done += static_cast<std::size_t>(wrote);
    }
  if (error == 0 && std::ferror(in)) error = EIO;
  std::fclose(in);
  if (out >= 0 && ::close(out) != 0 && error == 0) error = errno;
  OANET_CHECK(error == 0, "cannot write '", target, "' in place: ", std::strerror(error));
}

}  // namespace

AtomicFile::AtomicFile(std::string target, Writers writers, Owner owner)
    : target_(std::move(target)),
      replaced_(target_),
      in_place_(owner == Owner::kUser && written_in_place(target_)) {
  std::error_code error;
  if (in_place_) {
    temporary_ = fresh_temporary(target_);
  } else if (owner == Owner::kUser) {
    // A link is kept: the file it names is the one replaced.
    if (std::filesystem::is_symlink(target_, error))
      replaced_ = std::filesystem::weakly_canonical(target_, error).string();
    if (error || replaced_.empty()) replaced_ = target_;
    temporary_ = temporary_of(replaced_, writers);
  } else {
    temporary_ = temporary_of(target_, writers);
  }
  slot_ = claim_slot(temporary_);
}

void AtomicFile::commit() {
  OANET_CHECK(!injected_fault(), "cannot write '", target_, "': flushing '", temporary_,
              "' to disk failed: ", std::strerror(ENOSPC), " (injected by ", kFaultCommitVariable,
              ")");
  if (in_place_) {
    copy_in_place(temporary_, target_);
    abandon();  // the temporary is spent
    committed_ = true;
    return;
  }
  sync_to_disk(temporary_, O_RDONLY, target_);
  OANET_CHECK(std::rename(temporary_.c_str(), replaced_.c_str()) == 0, "cannot write '", target_,
              "': renaming '", temporary_, "' over it failed: ", std::strerror(errno));
  committed_ = true;
  release_slot(slot_);
  slot_ = -1;
  // The rename itself is durable once the folder's entry is on disk.
  const std::string folder = std::filesystem::absolute(replaced_).parent_path().string();
  sync_to_disk(folder, O_RDONLY | O_DIRECTORY, target_);
}

void AtomicFile::abandon() noexcept {
  if (!committed_) std::remove(temporary_.c_str());  // absent when nothing was written yet
  release_slot(slot_);
  slot_ = -1;
}

void write_new_file(const std::string& temporary, std::string_view contents,
                    const std::string& target) {
  std::FILE* out = std::fopen(temporary.c_str(), "wb");
  OANET_CHECK(out, "cannot write '", target, "': creating '", temporary,
              "' failed: ", std::strerror(errno));
  int error = std::fwrite(contents.data(), 1, contents.size(), out) == contents.size() ? 0 : errno;
  if (std::fclose(out) != 0 && error == 0) error = errno;  // fclose flushes the buffer
  OANET_CHECK(error == 0, "cannot write '", target, "': writing '", temporary,
              "' failed: ", std::strerror(error));
}

void write_file_atomically(const std::string& path, std::string_view contents, Writers writers,
                           Owner owner) {
  AtomicFile file(path, writers, owner);
  write_new_file(file.temporary(), contents, path);
  file.commit();
}

void remove_pending_temporaries() noexcept {
  for (PendingTemporary& p : pending)
    if (p.used.load()) ::unlink(p.path);
}

}  // namespace oanet
