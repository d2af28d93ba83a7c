// Which checkpoint `oanet match` and oanet::Matcher run: the one place that decides it, so that
// the default model, once one ships, is wired in here alone.
#pragma once
#include <optional>
#include <string>

namespace oanet {

// |given| when set (a .h5 checkpoint of this project); a PyTorch file (.pth, .pt, .tar) is an
// oanet::Error saying how to convert it. Without |given|: the installed default model — none
// ships yet, so an oanet::Error saying to pass a checkpoint.
std::string resolve_checkpoint(const std::optional<std::string>& given);

}  // namespace oanet
