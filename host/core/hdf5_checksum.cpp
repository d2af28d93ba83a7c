#include "host/core/hdf5_checksum.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <utility>

#include "base/error.h"

namespace oanet {
namespace {

constexpr char kMagic[] = "oanet-vk checksum 1\n";

std::uint32_t crc_of(std::uint32_t crc, const char* data, std::size_t size) {
  return static_cast<std::uint32_t>(
      crc32_z(crc, reinterpret_cast<const Bytef*>(data), static_cast<z_size_t>(size)));
}

// An open file descriptor, closed on scope exit.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

// Reads up to |size| bytes at the current offset; returns how many (short only at the end).
std::size_t read_fully(int fd, char* data, std::size_t size, const std::string& path) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(fd, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    OANET_CHECK(n >= 0, "cannot read '", path, "': ", std::strerror(errno));
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  return done;
}

// The checksum header of |header|: the text after the magic, or null when there is none.
const char* checksum_fields(const char* header, std::size_t got) {
  return got == kChecksumBlockBytes && std::strncmp(header, kMagic, std::strlen(kMagic)) == 0
             ? header + std::strlen(kMagic)
             : nullptr;
}

// The CRC-32 and byte count of everything after the user block of the open |fd|.
std::pair<std::uint32_t, std::uint64_t> body_checksum(int fd, const std::string& path) {
  std::vector<char> buffer(1 << 20);
  std::uint32_t crc = 0;
  std::uint64_t total = 0;
  OANET_CHECK(::lseek(fd, kChecksumBlockBytes, SEEK_SET) >= 0, "cannot read '", path,
              "': ", std::strerror(errno));
  for (std::size_t n; (n = read_fully(fd, buffer.data(), buffer.size(), path)) > 0;) {
    crc = crc_of(crc, buffer.data(), n);
    total += n;
  }
  return {crc, total};
}

}  // namespace

void restamp_checksum(const std::string& path) {
  const Descriptor file{::open(path.c_str(), O_RDWR | O_CLOEXEC)};
  OANET_CHECK(file.fd >= 0, "cannot update the checksum of '", path, "': ", std::strerror(errno));
  char header[kChecksumBlockBytes + 1] = {};
  if (!checksum_fields(header, read_fully(file.fd, header, kChecksumBlockBytes, path))) return;
  const auto [crc, bytes] = body_checksum(file.fd, path);
  std::memset(header, 0, sizeof header);
  std::snprintf(header, sizeof header, "%scrc32 %08" PRIx32 "\nbytes %" PRIu64 "\n", kMagic, crc,
                bytes);
  OANET_CHECK(::pwrite(file.fd, header, kChecksumBlockBytes, 0) ==
                  static_cast<ssize_t>(kChecksumBlockBytes),
              "cannot update the checksum of '", path, "': ", std::strerror(errno));
}

void stamp_checksum(std::vector<char>& image) {
  OANET_CHECK(image.size() >= kChecksumBlockBytes, "an HDF5 image of ", image.size(),
              " bytes has no user block of ", kChecksumBlockBytes);
  const std::size_t body = image.size() - kChecksumBlockBytes;
  char header[kChecksumBlockBytes] = {};
  std::snprintf(header, sizeof header, "%scrc32 %08" PRIx32 "\nbytes %zu\n", kMagic,
                crc_of(0, image.data() + kChecksumBlockBytes, body), body);
  std::memcpy(image.data(), header, sizeof header);
}

bool has_checksum(const std::string& path) {
  const Descriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  struct stat info {};
  if (file.fd < 0 || ::fstat(file.fd, &info) != 0 || !S_ISREG(info.st_mode)) return false;
  char header[kChecksumBlockBytes + 1] = {};
  return checksum_fields(header, read_fully(file.fd, header, kChecksumBlockBytes, path));
}

bool verify_checksum(const std::string& path) {
  // O_NONBLOCK: a FIFO opens at once (and is refused below) instead of waiting for a writer.
  const Descriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  OANET_CHECK(file.fd >= 0 || errno != ENOENT, "'", path, "' does not exist");
  OANET_CHECK(file.fd >= 0, "cannot read '", path, "': ", std::strerror(errno));
  struct stat info {};
  OANET_CHECK(::fstat(file.fd, &info) == 0, "cannot read '", path, "': ", std::strerror(errno));
  OANET_CHECK(S_ISREG(info.st_mode), "'", path,
              "' is not a regular file (a folder, device or FIFO); HDF5 files are read from "
              "files: pass the path of one");
  char header[kChecksumBlockBytes + 1] = {};
  const char* fields =
      checksum_fields(header, read_fully(file.fd, header, kChecksumBlockBytes, path));
  if (!fields) return false;
  std::uint32_t stored = 0;
  std::uint64_t bytes = 0;
  OANET_CHECK(std::sscanf(fields, "crc32 %8" SCNx32 "\nbytes %" SCNu64, &stored, &bytes) == 2, "'",
              path,
              "': its checksum header is damaged; the file is corrupt: restore it "
              "from a copy or write it again");
  const auto [crc, total] = body_checksum(file.fd, path);
  OANET_CHECK(total == bytes && crc == stored, "'", path, "' differs from the checksum oanet-vk ",
              "wrote into it (",
              total == bytes ? "" : "truncated or extended: ", total + kChecksumBlockBytes,
              " bytes, written as ", bytes + kChecksumBlockBytes,
              total == bytes ? "; a byte changed" : "",
              "): the file was damaged after it was written; restore it from a copy or write it "
              "again");
  return true;
}

}  // namespace oanet
