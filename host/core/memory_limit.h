// The memory of the machine, the bound that sizes declared by an input (a file's extent, a
// model's options) are checked against before anything is allocated: an allocation that cannot
// succeed fails in the allocator, far from the input that asked for it.
#pragma once
#include <cstdint>

namespace oanet {

// Physical memory in bytes (the largest uint64 when the system does not say).
std::uint64_t physical_memory_bytes();

}  // namespace oanet
