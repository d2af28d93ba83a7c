#include "host/match/match_filters.h"

#include <algorithm>

#include "base/error.h"

namespace oanet {
namespace {

// The stored training value of |key| (use_ratio / use_mutual), or -1 when not stored.
int trained_value(const Checkpoint& checkpoint, const char* key) {
  const auto it = checkpoint.metadata.numbers.find(key);
  return it == checkpoint.metadata.numbers.end() ? -1 : static_cast<int>(it->second);
}

// A stored |key| is 0, 1 or 2 (7, or 1.5, is a damaged or foreign file, not an option's value).
void check_trained_value(const Checkpoint& checkpoint, const char* key, const std::string& path) {
  const auto it = checkpoint.metadata.numbers.find(key);
  if (it == checkpoint.metadata.numbers.end()) return;
  const double v = it->second;
  OANET_CHECK(v == 0 || v == 1 || v == 2, path, ": the metadata's ", key, " is ", v,
              ": it must be 0 (ignore), 1 (filter) or 2 (side channel); the file is damaged or "
              "was not written by oanet train: write it again, or set ",
              key, " to override it");
}

std::string advice(const Checkpoint& checkpoint) {
  const int ratio = trained_value(checkpoint, "use_ratio");
  const int mutual = trained_value(checkpoint, "use_mutual");
  if (ratio >= 0 && mutual >= 0)
    return "it was trained with use_ratio " + std::to_string(ratio) + ", use_mutual " +
           std::to_string(mutual) + ": set use_ratio " + std::to_string(ratio) +
           " and use_mutual " + std::to_string(mutual);
  switch (checkpoint.config.side_channels) {
    case 0:
      return "set use_ratio 0|1 and use_mutual 0|1 (no side channel)";
    case 1:
      return "set use_ratio 2 or use_mutual 2 (the one it was trained with)";
    default:
      return "set use_ratio 2 and use_mutual 2";
  }
}

}  // namespace

DataOptions match_filters(const Checkpoint& checkpoint, int use_ratio, int use_mutual,
                          const std::string& path) {
  DataOptions o;
  o.use_ratio = use_ratio;
  o.use_mutual = use_mutual;
  if (o.use_ratio == kFromCheckpoint) check_trained_value(checkpoint, "use_ratio", path);
  if (o.use_mutual == kFromCheckpoint) check_trained_value(checkpoint, "use_mutual", path);
  if (o.use_ratio == kFromCheckpoint)
    o.use_ratio = std::max(0, trained_value(checkpoint, "use_ratio"));
  if (o.use_mutual == kFromCheckpoint)
    o.use_mutual = std::max(0, trained_value(checkpoint, "use_mutual"));
  o.validate();
  OANET_CHECK(o.side_channels() == checkpoint.config.side_channels, path, ": the model takes ",
              checkpoint.config.side_channels, " side channel(s) but use_ratio ", o.use_ratio,
              ", use_mutual ", o.use_mutual, " feed ", o.side_channels(), "; ", advice(checkpoint));
  return o;
}

}  // namespace oanet
