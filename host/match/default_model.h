// Which checkpoint `oanet match` and oanet::Matcher run: the one place that decides it, so that
// the default model, once one ships, is wired in here alone.
#pragma once
#include <optional>
#include <string>

namespace oanet {

// |given| when set (a .h5 checkpoint of this project); a PyTorch file (.pth, .pt, .tar) is an
// oanet::Error saying how to convert it. Without |given|, the default model (docs/models.md;
// its file name is OANET_DEFAULT_MODEL of cmake/models.cmake), the first that exists of:
// $OANET_MODEL, the installed <prefix>/share/oanet-vk/models/<name>, and this source tree's
// models/<name> (a build that was not installed). None: an OptionError on the field "checkpoint"
// (base/option_error.h).
std::string resolve_checkpoint(const std::optional<std::string>& given);

// The checkpoints `oanet match` chooses from. |primary|: resolve_checkpoint(given). |fundamental|:
// without |given| and where |primary| is an essential-mode model, a fundamental-mode model
// shipped next to it: the first *.h5 of its folder, by name, whose /config says
// use_fundamental (files that are not checkpoints are passed over).
struct MatchModels {
  std::string primary;
  std::optional<std::string> fundamental;
  bool given = false;  // |primary| was given (--checkpoint)
};
MatchModels match_models(const std::optional<std::string>& given);

// The checkpoint of a pair: the fundamental-mode one where an image's K is not known
// (|knows_both| false; host/match/intrinsics_sources.h) and there is one, else the primary.
const std::string& model_for_pair(const MatchModels& models, bool knows_both);

// Why model_for_pair chose |chosen|, in words for --json's model_choice and the summary.
std::string model_choice_reason(const MatchModels& models, const std::string& chosen,
                                bool knows_both);

}  // namespace oanet
