#include "tests/support/shipped_models.h"

#include <sstream>

namespace oanet::test {

std::string default_model_path() {
  return std::string(OANET_MODELS_DIR) + "/" + OANET_DEFAULT_MODEL;
}

std::vector<std::string> shipped_model_paths() {
  std::vector<std::string> paths;
  std::istringstream names(OANET_SHIPPED_MODELS);  // comma-separated (tests/CMakeLists.txt)
  for (std::string name; std::getline(names, name, ',');)
    paths.push_back(std::string(OANET_MODELS_DIR) + "/" + name);
  return paths;
}

}  // namespace oanet::test
