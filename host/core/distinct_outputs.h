// An output that is one of the command's inputs would be destroyed by the run that reads it
// (`eval d.h5 --save-predictions d.h5`): it is refused before any work. Files are compared by
// device and inode, so another spelling of the path, a link or a hard link is the same file.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace oanet {

// A path and what the command calls it ("--json", "DATA").
using NamedPath = std::pair<std::string, std::string>;

// Throws oanet::Error naming both when an existing regular file among |outputs| is also one of
// |inputs|. Empty paths, missing files and non-regular files (/dev/stdout) are never the same.
void check_outputs_are_not_inputs(const std::vector<NamedPath>& outputs,
                                  const std::vector<NamedPath>& inputs);

// Throws oanet::Error naming both when two of |outputs| are one file: the same path once made
// absolute with its links resolved, or one existing file. The later write would replace the
// earlier one (`dump --colmap OUT.txt --pairs-out OUT.txt`). Empty paths are skipped.
void check_outputs_are_distinct(const std::vector<NamedPath>& outputs);

}  // namespace oanet
