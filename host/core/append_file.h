// A log file that grows by whole lines: each line is one write(), and a write that fails (a
// full disk) or is short is cut back off, so the file never ends in a torn line that a later
// --resume would stop at. Errors name the path and the system's reason.
#pragma once
#include <string>
#include <string_view>

namespace oanet {

class AppendFile {
 public:
  // Opens the existing |path| (written whole by write_file_atomically) for appending.
  explicit AppendFile(std::string path);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  // Appends |line| whole, or throws oanet::Error and leaves the file as it was.
  void append(std::string_view line);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace oanet
