#include "host/match/default_model.h"

#include <cstdlib>
#include <filesystem>

#include "base/error.h"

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

}  // namespace

std::string resolve_checkpoint(const std::optional<std::string>& given) {
  if (!given.has_value() || given->empty()) {
    const std::optional<std::string> shipped = shipped_model();
    OANET_CHECK(shipped.has_value(),
                "no --checkpoint given and no default model installed; pass --checkpoint "
                "CKPT.h5 (written by `oanet train`, or converted from PyTorch by "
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

}  // namespace oanet
