// Collects every message of VK_LAYER_KHRONOS_validation (warnings and errors) through a debug
// messenger. Tests fail when count() is not zero after a test; the CLI prints them to stderr.
#pragma once
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

namespace oanet::rt {

class ValidationLog {
 public:
  void add(std::string message);
  std::size_t count() const;
  // Returns and clears the messages collected so far.
  std::vector<std::string> take();
  // Also print each message to stderr as it arrives (the CLI sets this).
  void set_echo(bool echo);

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
  bool echo_ = false;
};

}  // namespace oanet::rt
