#include "tools/cli/version.h"

#include "oanet_version.h"  // generated in the build folder

namespace oanet::cli {

std::string version_text() {
  return std::string("oanet ") + kVersion + " (git " + kGitCommit + ")";
}

}  // namespace oanet::cli
