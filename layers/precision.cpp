#include "layers/precision.h"

namespace oanet::layers {

std::string precision_name(Precision precision) {
  switch (precision) {
    case Precision::kFast:
      return "fast";
    case Precision::kExact:
      return "exact";
    case Precision::kHalf:
      return "half";
  }
  return "?";
}

rt::Element map_element(Precision precision) {
  return precision == Precision::kHalf ? rt::Element::kFloat16 : rt::Element::kFloat32;
}

std::string precision_unsupported(Precision precision, const rt::DeviceInfo& device) {
  if (precision != Precision::kHalf || device.supports_float16()) return "";
  return "precision half needs float16 storage buffers and RGBA16F uniform texel buffers; " +
         device.name + " lacks " + device.float16_missing() + " (fast is its float32 mode)";
}

void check_precision_runs(Precision precision, const rt::DeviceInfo& device) {
  const std::string why = precision_unsupported(precision, device);
  if (!why.empty()) throw PrecisionUnsupported(why);
}

std::optional<Precision> parse_precision(std::string_view name) {
  if (name == "fast") return Precision::kFast;
  if (name == "exact") return Precision::kExact;
  if (name == "half") return Precision::kHalf;
  return std::nullopt;
}

}  // namespace oanet::layers
