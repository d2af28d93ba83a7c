// The libFuzzer harnesses' one shared piece: the readers under test take a path (HDF5 opens files,
// not memory), so each input is written to a file of this process's own before it is read.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace oanet::fuzz {

// Writes |size| bytes to a per-process file under $TMPDIR (default /tmp) and returns its path;
// every call overwrites the same file, so a run leaves one file behind, not one per input.
std::string write_input_file(const std::uint8_t* data, std::size_t size, const char* suffix);

}  // namespace oanet::fuzz
