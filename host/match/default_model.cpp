#include "host/match/default_model.h"

#include <filesystem>

#include "host/core/error.h"

namespace oanet {

std::string resolve_checkpoint(const std::optional<std::string>& given) {
  OANET_CHECK(given.has_value() && !given->empty(),
              "no --checkpoint given and no default model installed; pass --checkpoint "
              "CKPT.h5 (written by `oanet train`, or converted from PyTorch by "
              "tools/import_pytorch_checkpoint.py)");
  const std::string extension = std::filesystem::path(*given).extension().string();
  OANET_CHECK(extension != ".pth" && extension != ".pt" && extension != ".tar", "checkpoint '",
              *given, "' is a PyTorch file: convert it first with `python3 "
              "tools/import_pytorch_checkpoint.py ", *given, " OUT.h5` and pass OUT.h5");
  return *given;
}

}  // namespace oanet
