// What `oanet --version` and `oanet <command> --version` print, and what keys the caches that a
// new build must not trust (backends/device_auto.h).
#pragma once
#include <string>

namespace oanet {

// "oanet 0.2.0 (git 1ab90fe)": CMake's project(VERSION) and the commit the build was configured
// from (cmake/version.cmake; "unknown" outside a git checkout, "-dirty" with local changes).
std::string version_text();

}  // namespace oanet
