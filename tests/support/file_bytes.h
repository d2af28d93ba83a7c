// A file's bytes read whole, and bytes written as a file: for tests that damage files or craft them.
#pragma once
#include <fstream>
#include <iterator>
#include <string>

namespace oanet::test {

inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

}  // namespace oanet::test
