// HDF5 files without an oanet-vk checksum (host/core/hdf5_checksum.h: written by the published
// code, h5py or another tool) are read in a child process first: fork, run the very read the
// caller is about to run, report, and only then run it here. A crash of libhdf5 there (a one-byte
// change of a checkpoint segfaults libhdf5 1.10.8 in H5Aget_name_by_idx) or a read that does not
// end becomes an oanet::Error naming the file (the CLI's exit code 3), and this process never
// parses it. The child starts from a copy of this process's memory and runs the same code, so a
// crash that depends on the library's state (its free lists, what it read before) happens there
// too. An error the read reports is left to the read here, which throws it again. Cost:
// docs/reliability.md, "HDF5 files that crash their parser".
#pragma once
#include <functional>
#include <string>

#include "host/core/hdf5_checksum.h"

namespace oanet {

// The longest a child may take to read a file; longer is reported as a read that hangs.
inline constexpr unsigned kProbeSeconds = 600;

// Runs |read| in a forked child process and waits for it; throws oanet::Error naming |path| when
// the child is killed by a signal (a crash, or kProbeSeconds spent) or exits otherwise than
// normally or by an oanet::Error.
void read_in_child(const std::string& path, const std::function<void()>& read);

// read() run here, after read_in_child(path, read) where |path| carries no checksum.
template <class Read>
auto read_hdf5_file(const std::string& path, Read&& read) -> decltype(read()) {
  if (!has_checksum(path)) read_in_child(path, [&] { (void)read(); });
  return read();
}

}  // namespace oanet
