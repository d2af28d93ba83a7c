#include "runtime/fault_injection.h"

#include <charconv>

#include "base/error.h"

namespace oanet::rt {

FaultInjector::FaultInjector(const std::string& spec) : spec_(spec) {
  if (spec.empty()) return;
  const std::size_t at = spec.find('@');
  const std::string name = spec.substr(0, at);
  if (name == "device_lost") kind_ = FaultKind::DeviceLost;
  else if (name == "submit") kind_ = FaultKind::SubmitFailed;
  else if (name == "oom") kind_ = FaultKind::OutOfDeviceMemory;
  at_ = 1;
  bool ok = kind_ != FaultKind::None;
  if (ok && at != std::string::npos) {
    const char* first = spec.data() + at + 1;
    const char* last = spec.data() + spec.size();
    const auto [end, error] = std::from_chars(first, last, at_);
    ok = error == std::errc() && end == last && at_ >= 1;
  }
  OANET_CHECK(ok, "OANET_FAULT='", spec,
              "' is not a fault: use device_lost@K, submit@K or oom@K with K >= 1 (or unset it)");
}

bool FaultInjector::count() {
  if (fired_ || ++seen_ != at_) return false;
  fired_ = true;
  return true;
}

FaultKind FaultInjector::on_submission() {
  if (kind_ != FaultKind::DeviceLost && kind_ != FaultKind::SubmitFailed) return FaultKind::None;
  return count() ? kind_ : FaultKind::None;
}

bool FaultInjector::allocation_fails() { return kind_ == FaultKind::OutOfDeviceMemory && count(); }

std::string FaultInjector::describe() const { return "injected by OANET_FAULT=" + spec_; }

}  // namespace oanet::rt
