#include "host/reference/reference_footprint.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>

#include "base/error.h"

namespace oanet::reference {
namespace {

// Floats one pair keeps in one stage (the Saved structs of oan_block.h and its layers): a
// NormActConv over c channels of p positions keeps its BatchNorm x̂ and its ReLU output, and with
// an InstanceNorm first that one's output too.
std::uint64_t stage_floats(const ModelConfig& config, int stage, std::uint64_t n) {
  const std::uint64_t c = config.net_channels, k = config.clusters;
  const std::uint64_t h = config.blocks_per_part();
  const std::uint64_t unit_in = 3, unit_bn = 2;  // per channel and position: with / without IN
  const std::uint64_t pointcn = unit_in * c + c + unit_in * c + c;  // two units, hidden, output
  std::uint64_t per_point = config.stage_input_channels(stage) + c;  // stage input, conv1
  per_point += h * pointcn;                                          // l1_1
  per_point += unit_in * c + k;                                      // down1: embed, S
  per_point += unit_in * c + k + c;                                  // up1: embed, S, output
  per_point += 2 * c;                                                // the concatenation
  per_point += (unit_in * 2 * c + c + unit_in * c + c) + (h - 1) * pointcn;  // l1_2
  per_point += 4;  // logits, weights, residual, d_logits
  const std::uint64_t oafilter = (unit_in + unit_bn + unit_in) * c * k + c * k;
  const std::uint64_t per_pair = c * k + h * oafilter;  // down1's output, l2
  return per_point * n + per_pair;
}

}  // namespace

std::uint64_t reference_saved_bytes(const ModelConfig& config, std::int64_t batch,
                                    std::int64_t points) {
  std::uint64_t floats = 0;
  for (int s = 0; s < config.stages(); ++s) floats += stage_floats(config, s, points);
  return floats * std::uint64_t(batch) * sizeof(float);
}

std::uint64_t reference_peak_bytes(const ModelConfig& config, std::int64_t batch,
                                   std::int64_t points, bool training) {
  const std::uint64_t saved = reference_saved_bytes(config, batch, points);
  if (!training) return saved;
  // The backward's gradient maps of one block, live at once: a few 2C×N maps and the assignment's
  // gradient. `oanet bench model --device cpu` at N 2000 and 8000 (B 1, one thread): peak RSS
  // minus the process's 62-68 MiB without a shape, 162 and 606 MiB, equal to this within 2%.
  const std::uint64_t c = config.net_channels, k = config.clusters;
  return saved + std::uint64_t(batch) * points * (6 * c + 2 * k) * sizeof(float);
}

void check_reference_fits(const ModelConfig& config, std::int64_t batch, std::int64_t points,
                          bool training, std::uint64_t held_bytes, std::uint64_t available_bytes) {
  const auto need = [&](std::int64_t n) { return reference_peak_bytes(config, batch, n, training); };
  const auto fits = [&](std::int64_t n) {
    return need(n) <= held_bytes || need(n) - held_bytes <= available_bytes;
  };
  if (fits(points)) return;
  std::int64_t lo = 0, hi = points;  // the largest N that fits: fits(lo), !fits(hi)
  while (hi - lo > 1) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    (fits(mid) ? lo : hi) = mid;
  }
  throw ShapeTooLarge(detail::concat(
      "N = ", points, " correspondences at batch size ", batch, " (C ", config.net_channels,
      ", K ", config.clusters, ", depth ", config.net_depth, ") need ", need(points) >> 20,
      " MiB of host memory for the CPU reference's ", training ? "training step" : "forward",
      ", but ", (available_bytes + held_bytes) >> 20, " MiB are available",
      lo > 0 ? detail::concat("; at this batch size N up to ", lo,
                              " fits: subsample the correspondences or use a smaller batch")
             : std::string("; use a smaller batch or a smaller model")));
}

namespace {

// Whether the line of |path| that starts with |key| holds a number; if so, |value| is it times
// |scale| (cgroup files hold "max" when unlimited).
bool read_number(const char* path, const std::string& key, std::uint64_t scale,
                 std::uint64_t& value) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0) continue;
    const std::size_t at = line.find_first_of("0123456789", key.size());
    if (at == std::string::npos) return false;
    value = std::stoull(line.substr(at)) * scale;
    return true;
  }
  return false;
}

}  // namespace

std::uint64_t available_host_memory() {
  std::uint64_t available = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t kib = 0;
  if (read_number("/proc/meminfo", "MemAvailable:", 1024, kib)) available = kib;
  std::uint64_t limit = 0, current = 0;
  if (read_number("/sys/fs/cgroup/memory.max", "", 1, limit) &&
      read_number("/sys/fs/cgroup/memory.current", "", 1, current))
    available = std::min(available, limit > current ? limit - current : 0);
  if (const char* cap = std::getenv("OANET_HOST_MEMORY_MIB"); cap && *cap) {
    const std::string text(cap);
    OANET_CHECK(text.find_first_not_of("0123456789") == std::string::npos && text.size() <= 12,
                "OANET_HOST_MEMORY_MIB must be a whole number of MiB, got '", text, "'");
    available = std::min<std::uint64_t>(available, std::stoull(text) << 20);
  }
  return available;
}

}  // namespace oanet::reference
