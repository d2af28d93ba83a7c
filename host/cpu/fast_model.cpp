#include "host/cpu/fast_network.h"
#include "host/reference/oanet_model_impl.h"

namespace oanet::reference {

template class OanetModel<float, cpu::FastNetwork>;
template class OanetModel<double, cpu::FastNetwork>;

}  // namespace oanet::reference
