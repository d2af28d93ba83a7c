#include "layers/precision.h"

namespace oanet::layers {

std::string precision_name(Precision precision) {
  return precision == Precision::kFast ? "fast" : "exact";
}

std::optional<Precision> parse_precision(std::string_view name) {
  if (name == "fast") return Precision::kFast;
  if (name == "exact") return Precision::kExact;
  return std::nullopt;
}

}  // namespace oanet::layers
