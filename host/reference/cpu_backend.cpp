#include "host/reference/cpu_backend.h"

namespace oanet::reference {

template class CpuModelBackend<ReferenceNetwork>;

}  // namespace oanet::reference
