// HDF5 files without an oanet-vk checksum (host/core/hdf5_checksum.h: written by the published
// code, h5py or another tool) are parsed by libhdf5 in a child process first: fork, open the file
// and visit every object, link, attribute (name, type, value) and dataset (extent, type,
// storage, chunk index) that a reader could touch, and report. A crash of the library there
// (a one-byte change of a checkpoint segfaults libhdf5 1.10.8 in H5Aget_name_by_idx) or a parse
// that does not end becomes an oanet::Error naming the file (the CLI's exit code 3), and the
// process that would have crashed never parses it. An error the library reports is left to the
// reader, whose message is the more precise. Cost: docs/reliability.md, "HDF5 files".
#pragma once
#include <string>

namespace oanet {

// The longest a child may take to visit a file; longer is reported as a parse that hangs.
inline constexpr unsigned kProbeSeconds = 60;

// Throws oanet::Error naming |path| when libhdf5 crashes or hangs parsing it in a child process.
void probe_hdf5_in_child(const std::string& path);

}  // namespace oanet
