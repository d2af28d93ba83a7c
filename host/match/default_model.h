// Which checkpoint `oanet match` and oanet::Matcher run: the one place that decides it, so that
// the default model, once one ships, is wired in here alone.
#pragma once
#include <optional>
#include <string>

namespace oanet {

// |given| when set (a .h5 checkpoint of this project); a PyTorch file (.pth, .pt, .tar) is an
// oanet::Error saying how to convert it. Without |given|, the shipped model (docs/models.md), the
// first that exists of: $OANET_MODEL, the installed <prefix>/share/oanet-vk/models/
// oanet_strecha_small.h5, and this source tree's models/oanet_strecha_small.h5 (a build that was
// not installed). None: an oanet::Error saying to pass --checkpoint.
std::string resolve_checkpoint(const std::optional<std::string>& given);

}  // namespace oanet
