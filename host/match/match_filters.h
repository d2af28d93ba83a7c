// use_ratio / use_mutual for matching with a checkpoint: what it was trained with unless given,
// and a model's side channels must be exactly the ones the options feed.
#pragma once
#include <string>

#include "host/core/checkpoint.h"
#include "host/data/dataset.h"

namespace oanet {

inline constexpr int kFromCheckpoint = -1;  // use_ratio / use_mutual not given

// |use_ratio|, |use_mutual|: 0, 1, 2 or kFromCheckpoint (the values `oanet train` stored in the
// checkpoint's metadata; 0 for a checkpoint without them). Throws oanet::Error naming |path| and
// the flags to pass when the model's side channels differ from what the options give.
DataOptions match_filters(const Checkpoint& checkpoint, int use_ratio, int use_mutual,
                          const std::string& path);

}  // namespace oanet
