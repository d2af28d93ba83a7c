#include "host/match/default_model.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "base/error.h"
#include "base/option_error.h"
#include "host/core/checkpoint.h"
#include "host/core/hdf5_file.h"

namespace oanet {

namespace {

std::optional<std::string> shipped_model() {
  if (const char* chosen = std::getenv("OANET_MODEL"); chosen && *chosen) {
    OANET_CHECK(std::filesystem::is_regular_file(chosen), "OANET_MODEL=", chosen,
                " is not a file: point it at a checkpoint, or unset it for the shipped model");
    return std::string(chosen);
  }
  for (const char* path : {OANET_INSTALLED_MODEL, OANET_SOURCE_MODEL})
    if (std::filesystem::is_regular_file(path)) return std::string(path);
  return std::nullopt;
}

bool is_fundamental_checkpoint(const std::filesystem::path& path) {
  try {
    const Hdf5File file(path.string(), Hdf5File::Mode::kRead);
    return file.exists("/config") && read_model_config(file, "/config").use_fundamental;
  } catch (const Error&) {
    return false;  // not a checkpoint of this project
  }
}

std::optional<std::string> fundamental_model_next_to(const std::string& primary) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(primary).parent_path();
  std::error_code error;
  std::vector<fs::path> candidates;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, error))
    if (e.is_regular_file() && e.path().extension() == ".h5" &&
        !fs::equivalent(e.path(), primary, error))
      candidates.push_back(e.path());
  std::sort(candidates.begin(), candidates.end());
  for (const fs::path& p : candidates)
    if (is_fundamental_checkpoint(p)) return p.string();
  return std::nullopt;
}

}  // namespace

std::string resolve_checkpoint(const std::optional<std::string>& given) {
  if (!given.has_value() || given->empty()) {
    const std::optional<std::string> shipped = shipped_model();
    if (!shipped)
      throw OptionError("checkpoint",
                        "none given and no default model installed; give a checkpoint CKPT.h5 "
                        "(written by `oanet train`, or converted from PyTorch by "
                        "tools/import_pytorch_checkpoint.py)");
    return *shipped;
  }
  const std::string extension = std::filesystem::path(*given).extension().string();
  OANET_CHECK(extension != ".pth" && extension != ".pt" && extension != ".tar", "checkpoint '",
              *given,
              "' is a PyTorch file: convert it first with `python3 "
              "tools/import_pytorch_checkpoint.py ",
              *given, " OUT.h5` and pass OUT.h5");
  return *given;
}

MatchModels match_models(const std::optional<std::string>& given) {
  MatchModels models;
  models.primary = resolve_checkpoint(given);
  models.given = given && !given->empty();
  if (!models.given && !is_fundamental_checkpoint(models.primary))
    models.fundamental = fundamental_model_next_to(models.primary);
  return models;
}

const std::string& model_for_pair(const MatchModels& models, bool knows_both) {
  return !knows_both && models.fundamental ? *models.fundamental : models.primary;
}

std::string model_choice_reason(const MatchModels& models, const std::string& chosen,
                                bool knows_both) {
  if (models.given) return "the checkpoint given";
  if (models.fundamental && chosen == *models.fundamental)
    return "the fundamental-mode model shipped next to the default one: an image has no K";
  if (knows_both || models.fundamental) return "the default model";
  return "the default model; no fundamental-mode model is installed next to it";
}

}  // namespace oanet
