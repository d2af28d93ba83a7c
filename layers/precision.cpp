#include "layers/precision.h"

#include <array>

namespace oanet::layers {
namespace {

// The one table of precision names: each names a Vulkan mode, a CPU network's, or both.
struct NamedPrecision {
  std::string_view name;
  std::optional<Precision> vulkan;
  std::optional<CpuPrecision> cpu;
};
constexpr std::array<NamedPrecision, 5> kPrecisions = {{
    {"fast", Precision::kFast, CpuPrecision::kFast},
    {"exact", Precision::kExact, std::nullopt},
    {"half", Precision::kHalf, std::nullopt},
    {"float", std::nullopt, CpuPrecision::kFloat},
    {"double", std::nullopt, CpuPrecision::kDouble},
}};

const NamedPrecision* find(std::string_view name) {
  for (const NamedPrecision& p : kPrecisions)
    if (p.name == name) return &p;
  return nullptr;
}

// "fast, exact and half": |of|'s names in words.
std::string listed(PrecisionsOf of) {
  const std::vector<std::string> names = precision_choices(of);
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return out;
}

}  // namespace

std::vector<std::string> precision_choices(PrecisionsOf of) {
  std::vector<std::string> names;
  for (const NamedPrecision& p : kPrecisions)
    if (of == PrecisionsOf::kBoth || (of == PrecisionsOf::kVulkan && p.vulkan) ||
        (of == PrecisionsOf::kCpu && p.cpu))
      names.emplace_back(p.name);
  return names;
}

std::string precision_name(Precision precision) {
  for (const NamedPrecision& p : kPrecisions)
    if (p.vulkan == precision) return std::string(p.name);
  return "?";
}

std::string precision_name(CpuPrecision precision) {
  for (const NamedPrecision& p : kPrecisions)
    if (p.cpu == precision) return std::string(p.name);
  return "?";
}

std::optional<Precision> parse_precision(std::string_view name) {
  const NamedPrecision* p = find(name);
  return p ? p->vulkan : std::nullopt;
}

Precision vulkan_precision(std::string_view name, Precision default_mode) {
  if (name.empty()) return default_mode;
  const NamedPrecision* p = find(name);
  if (p && p->vulkan) return *p->vulkan;
  const std::string modes = "the Vulkan modes are " + listed(PrecisionsOf::kVulkan);
  if (p && p->cpu == CpuPrecision::kFloat)
    throw PrecisionUnsupported("float is the CPU reference's; on Vulkan use " +
                               precision_name(Precision::kExact) +
                               " (the forward rounded where the CPU reference's float path "
                               "rounds) or " +
                               precision_name(Precision::kFast) + " (" + modes + ")");
  if (p)
    throw PrecisionUnsupported(std::string(name) + " does not run on Vulkan (" + modes +
                               "; it is the CPU's)");
  throw PrecisionUnsupported("'" + std::string(name) + "' is no precision: " + modes +
                             ", the CPU's " + listed(PrecisionsOf::kCpu));
}

CpuPrecision cpu_precision(std::string_view name, CpuPrecision default_mode) {
  if (name.empty()) return default_mode;
  const NamedPrecision* p = find(name);
  if (p && p->cpu) return *p->cpu;
  const std::string scalars = "the CPU runs " + listed(PrecisionsOf::kCpu);
  if (p)
    throw PrecisionUnsupported(std::string(name) + " does not run on the CPU (" + scalars + "; " +
                               listed(PrecisionsOf::kVulkan) + " are the Vulkan modes)");
  throw PrecisionUnsupported("'" + std::string(name) + "' is no precision: " + scalars +
                             ", the Vulkan modes are " + listed(PrecisionsOf::kVulkan));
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

}  // namespace oanet::layers
