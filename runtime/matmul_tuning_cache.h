// The matmul tuning cache: one JSON file, `matmul_tuning.json` in $OANET_CACHE_DIR, else in
// $XDG_CACHE_HOME/oanet-vk/, else in ~/.cache/oanet-vk/, with one entry per device (vendor ID,
// device ID, driver name): its key (runtime/matmul_tuning.h), the shapes and candidates measured
// with their GFLOP/s, and the choice.
//
// Nothing read is trusted: a file that is not regular (a FIFO, a link to /dev/zero) or larger than
// a cache is refused unread; a file that cannot be read or parsed or has another format, an entry
// whose fields are not counts in range (a negative or 4096-wide tile), an entry of this device with
// another driver version or kernel version, or a choice the device or the kernel cannot run
// (check_matmul_config) is ignored with one line on stderr naming the file and the reason, and the
// caller re-tunes. Rewriting replaces whatever is at the path (`oanet tune` repairs any cache);
// entries of other devices are kept.
#pragma once
#include <optional>
#include <string>

#include "runtime/matmul_tuning.h"

namespace oanet::rt {

// The cache file from the environment; empty when no folder can be named (no HOME either).
std::string matmul_tuning_cache_path();

// The trusted tuning of |device| in the file at |path|, or none (a missing file or no entry of
// this device is silent; anything untrusted warns).
std::optional<MatmulTuning> read_matmul_tuning(const std::string& path, const DeviceInfo& device);

// Stores |tuning| as |device|'s entry of the file at |path| (creating its folder), atomically: the
// whole file goes to a temporary file in the same folder, which is synced and renamed over it.
// Throws oanet::Error naming the file and the call that failed.
void write_matmul_tuning(const std::string& path, const DeviceInfo& device,
                         const MatmulTuning& tuning);

}  // namespace oanet::rt
