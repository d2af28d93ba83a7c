#include "runtime/validation_log.h"

#include <cstdio>
#include <utility>

namespace oanet::rt {

void ValidationLog::add(std::string message) {
  std::lock_guard lock(mutex_);
  if (echo_) std::fprintf(stderr, "vulkan validation: %s\n", message.c_str());
  messages_.push_back(std::move(message));
}

std::size_t ValidationLog::count() const {
  std::lock_guard lock(mutex_);
  return messages_.size();
}

std::vector<std::string> ValidationLog::take() {
  std::lock_guard lock(mutex_);
  return std::exchange(messages_, {});
}

void ValidationLog::set_echo(bool echo) {
  std::lock_guard lock(mutex_);
  echo_ = echo;
}

}  // namespace oanet::rt
