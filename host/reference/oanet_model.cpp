#include "host/reference/oanet_model_impl.h"

namespace oanet::reference {

template class OanetModel<float>;
template class OanetModel<double>;

}  // namespace oanet::reference
