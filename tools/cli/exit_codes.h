// The exit codes of `oanet` (documented in README.md) and the error that means "bad command line".
// main.cpp is the only place that turns errors into exit codes.
#pragma once
#include <stdexcept>

namespace oanet::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitFailed = 1,      // the command ran and its check failed (parity, compare-cpu, tests)
  kExitUsage = 2,       // bad command line, or a --precision the device cannot run
  kExitBadInput = 3,    // an input file or value was wrong (the message says which), or asked
                        // for more device memory than there is
  kExitNoDevice = 4,    // a Vulkan device was required and none is usable, was lost, or failed
  kExitRankFailed = 5,  // data-parallel training: another rank died, hung or failed
};

// A bad command line: exit code kExitUsage, the message on stderr.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace oanet::cli
