#include "host/cpu/fast_cpu_backend.h"

namespace oanet::reference {

template class CpuModelBackend<cpu::FastNetwork>;

}  // namespace oanet::reference
