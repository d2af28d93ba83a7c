#include "base/version.h"

#include "oanet_version.h"  // generated in the build folder

namespace oanet {

std::string version_text() {
  return std::string("oanet ") + kVersion + " (git " + kGitCommit + ")";
}

}  // namespace oanet
