// Fault injection: makes the runtime fail the way a real device can, at a chosen moment, so the
// callers' error paths (a clear message, the right exit code, files left intact) can be tested on
// any device, lavapipe included.
//
//   OANET_FAULT=device_lost@K   the K-th queue submission completes, then reports
//                               VK_ERROR_DEVICE_LOST; the context is lost from then on
//   OANET_FAULT=submit@K        the K-th vkQueueSubmit fails (VK_ERROR_OUT_OF_HOST_MEMORY) and
//                               submits nothing
//   OANET_FAULT=oom@K           the K-th device memory block allocation fails
//                               (VK_ERROR_OUT_OF_DEVICE_MEMORY)
//
// K counts from 1 per Context and defaults to 1 ("oom" = the first allocation). Unset or empty:
// no fault, and the checks cost one integer comparison.
#pragma once
#include <cstdint>
#include <string>

namespace oanet::rt {

enum class FaultKind { None, DeviceLost, SubmitFailed, OutOfDeviceMemory };

class FaultInjector {
 public:
  FaultInjector() = default;
  // Parses the OANET_FAULT syntax; throws oanet::Error naming OANET_FAULT and the accepted forms.
  explicit FaultInjector(const std::string& spec);

  // Counts one queue submission; the fault to inject on it (None almost always).
  FaultKind on_submission();
  // Counts one device memory allocation; true when it is the one to fail.
  bool allocation_fails();
  // "OANET_FAULT=<spec>", for error messages, so an injected failure is never mistaken for a real one.
  std::string describe() const;

 private:
  bool count();

  FaultKind kind_ = FaultKind::None;
  std::uint64_t at_ = 0;
  std::uint64_t seen_ = 0;
  bool fired_ = false;
  std::string spec_;
};

}  // namespace oanet::rt
