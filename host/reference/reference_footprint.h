// What the CPU reference (OanetModel<float>) allocates for a batch of shape (B, N), known before it
// allocates: the activations every stage saves for its backward and module outputs, and in
// training the backward's transient maps. CpuBackend checks a shape against the host's available
// memory first, so one that cannot fit fails at once with the sizes, instead of after gigabytes
// were allocated or by the kernel's OOM killer.
#pragma once
#include <cstdint>

#include "host/core/config.h"

namespace oanet::reference {

// Bytes of the activations a forward at (B, N) keeps (float32; the parameter, gradient and
// running-statistics arenas are allocated with the model and not counted).
// tests/reference/test_reference_footprint holds it to the heap the forward really keeps.
std::uint64_t reference_saved_bytes(const ModelConfig& config, std::int64_t batch,
                                    std::int64_t points);
// The saved bytes, and in training the backward's transient maps on top (calibrated by peak RSS).
std::uint64_t reference_peak_bytes(const ModelConfig& config, std::int64_t batch,
                                   std::int64_t points, bool training);

// Throws ShapeTooLarge (base/error.h) when a forward (training: forward and backward) at
// (B, N) needs more than |held_bytes| (what the model's earlier, larger shapes already allocated)
// plus |available_bytes|. The message names the shape, the need, what is available and the
// largest N that would fit at this batch.
void check_reference_fits(const ModelConfig& config, std::int64_t batch, std::int64_t points,
                          bool training, std::uint64_t held_bytes, std::uint64_t available_bytes);

// The host memory available to a new allocation: MemAvailable of /proc/meminfo, no more than the
// cgroup's memory.max allows beyond its memory.current, and no more than $OANET_HOST_MEMORY_MIB
// (a cap a user sets on a shared machine); UINT64_MAX where none is known. A malformed cap
// throws Error naming it.
std::uint64_t available_host_memory();

}  // namespace oanet::reference
