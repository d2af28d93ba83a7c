// The fast CPU network (fast_network.h) as a ModelBackend, in float: what `--device cpu` and a
// `--device auto` without a GPU run unless `--precision float` asks for the CPU reference.
#pragma once
#include "host/cpu/fast_network.h"
#include "host/reference/cpu_backend.h"

namespace oanet::cpu {

using FastCpuBackend = reference::CpuModelBackend<FastNetwork>;

}  // namespace oanet::cpu

namespace oanet::reference {
extern template class CpuModelBackend<cpu::FastNetwork>;
}  // namespace oanet::reference
