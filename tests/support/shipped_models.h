// The shipped models of cmake/models.cmake (docs/models.md) in this source tree's models/.
#pragma once
#include <string>
#include <vector>

namespace oanet::test {

// models/<OANET_DEFAULT_MODEL>: what runs without a checkpoint (host/match/default_model.h).
std::string default_model_path();
// models/<name> for every name of OANET_SHIPPED_MODELS, in its order, the default among them.
std::vector<std::string> shipped_model_paths();

}  // namespace oanet::test
